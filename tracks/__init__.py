"""The shipped tracks, as package data."""
