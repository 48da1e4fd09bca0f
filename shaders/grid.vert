#version 330 core
// Ground grid lines (GL_LINES): world position and line kind
// (0 minor, 1 major, 2 world X axis, 3 world Z axis).
in vec3 in_pos;
in float in_kind;
uniform mat4 u_view_proj;
uniform float u_height;     // the lines are built at y = 0
out vec3 v_world;
flat out int v_kind;
void main() {
    v_world = in_pos + vec3(0.0, u_height, 0.0);
    v_kind = int(in_kind + 0.5);
    gl_Position = u_view_proj * vec4(v_world, 1.0);
}
