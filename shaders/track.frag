#version 330 core
#include "track_body.glsl"
