#version 330 core
// A camera-facing quad around the end effector; ring.frag cuts the ring out of it.
in vec2 in_pos;            // quad corner in [-1, 1]^2
uniform mat4 u_view_proj;
uniform vec3 u_cam_right;
uniform vec3 u_cam_up;
uniform vec3 u_center;
uniform float u_radius;    // outer radius, file units
out vec2 v_uv;
void main() {
    v_uv = in_pos;
    vec3 p = u_center + (u_cam_right * in_pos.x + u_cam_up * in_pos.y) * u_radius;
    gl_Position = u_view_proj * vec4(p, 1.0);
}
