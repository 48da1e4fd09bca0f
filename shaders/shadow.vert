#version 330 core
// A ground quad under the skeleton for the soft contact shadow.
in vec2 in_pos;              // [-1, 1]^2
uniform mat4 u_view_proj;
uniform vec2 u_center;       // (x, z)
uniform float u_radius;      // file units
uniform float u_height;
out vec2 v_uv;
void main() {
    v_uv = in_pos;
    vec2 p = u_center + in_pos * u_radius * 1.6;
    gl_Position = u_view_proj * vec4(p.x, u_height, p.y, 1.0);
}
