"""Components: plain data attached to esper entities. No logic lives here."""
