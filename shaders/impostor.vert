#version 330 core
// Ray-cast bones and spheres, one instanced draw: each instance rasterises a box around
// its shape, the fragment shader intersects the view ray with the exact surface.
// Instance: i_a, i_b segment end points; i_radius = (radius at a, radius at b);
// a zero-length segment is a sphere of radius i_radius.x.
in vec3 in_pos;        // unit cube corner, components in {-1, 1}
in vec3 i_a;
in vec3 i_b;
in vec2 i_radius;
in vec4 i_color;       // rgb (sRGB), a = emissive amount

uniform mat4 u_view_proj;

out vec3 v_world;
flat out vec3 v_a;
flat out vec4 v_axis;  // xyz unit axis, w length (0 for a sphere)
flat out vec2 v_radius;
flat out vec4 v_color;

void main() {
    vec3 axis = i_b - i_a;
    float len = length(axis);
    vec3 p;
    if (len <= 1e-6 * i_radius.x) {
        p = i_a + in_pos * i_radius.x;
        v_axis = vec4(0.0, 1.0, 0.0, 0.0);
    } else {
        vec3 w = axis / len;
        vec3 helper = abs(w.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
        vec3 u = normalize(cross(helper, w));
        vec3 v = cross(w, u);
        // a square frustum whose end squares circumscribe the end circles holds the cone
        float f = in_pos.y * 0.5 + 0.5;
        float r = mix(i_radius.x, i_radius.y, f) * 1.02;
        p = i_a + w * (f * len) + (u * in_pos.x + v * in_pos.z) * r;
        v_axis = vec4(w, len);
    }
    v_world = p;
    v_a = i_a;
    v_radius = i_radius;
    v_color = i_color;
    gl_Position = u_view_proj * vec4(p, 1.0);
}
