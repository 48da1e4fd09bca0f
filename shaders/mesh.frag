#version 330 core
// Robot meshes, lit as the bones are (lighting.glsl); both faces of a triangle are lit.
in vec3 v_world;
in vec3 v_normal;
in vec3 v_color;

uniform vec3 u_eye;

out vec4 f_color;

#include "lighting.glsl"

void main() {
    vec3 V = normalize(u_eye - v_world);
    vec3 n = normalize(v_normal);
    if (dot(n, V) < 0.0) n = -n;
    f_color = vec4(shade(n, V, v_color, 0.0), 1.0);
}
