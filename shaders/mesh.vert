#version 330 core
// Robot meshes, one draw for the whole robot: each vertex names its body, whose world
// frame (rows of [R | t]) is read from a 3-texel-wide float texture, one row per body.
in vec3 in_pos;     // body frame, metres
in vec3 in_normal;  // body frame, unit
in float in_body;   // body index
in vec3 in_color;   // sRGB

uniform mat4 u_view_proj;
uniform sampler2D u_frames;

out vec3 v_world;
out vec3 v_normal;
out vec3 v_color;

void main() {
    int b = int(in_body + 0.5);
    vec4 r0 = texelFetch(u_frames, ivec2(0, b), 0);
    vec4 r1 = texelFetch(u_frames, ivec2(1, b), 0);
    vec4 r2 = texelFetch(u_frames, ivec2(2, b), 0);
    vec4 p = vec4(in_pos, 1.0);
    v_world = vec3(dot(r0, p), dot(r1, p), dot(r2, p));
    v_normal = vec3(dot(r0.xyz, in_normal), dot(r1.xyz, in_normal), dot(r2.xyz, in_normal));
    v_color = in_color;
    gl_Position = u_view_proj * vec4(v_world, 1.0);
}
