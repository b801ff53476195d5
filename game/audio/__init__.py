"""Sound: synthesized at start-up (synth), played through SDL's audio (mixer), the engine's
gliding pitch (engine). What plays when is decided by gforce.systems.sound."""
