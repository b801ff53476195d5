#version 330 core
#define SURFACE_BLEND
#include "track_body.glsl"
