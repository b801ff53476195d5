"""GLSL 330 core shader sources, shipped as package data."""
