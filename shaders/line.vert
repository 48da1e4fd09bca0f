#version 330 core
// Line vertices with a running length along the line (for dashes).
in vec3 in_pos;
in float in_along;
uniform mat4 u_view_proj;
out float v_along;
void main() {
    v_along = in_along;
    gl_Position = u_view_proj * vec4(in_pos, 1.0);
}
