#version 330 core
// Full-screen triangle from gl_VertexID with the vertical gradient computed per vertex
// (the rasteriser interpolates it: the fragment stage stays trivial, which matters on
// software GL where a full-screen pass is the largest cost of a frame).
uniform vec3 u_top;      // sRGB at the top edge
uniform vec3 u_bottom;   // sRGB at the bottom edge
out vec3 v_color;
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));  // uv, 0..2
    v_color = u_bottom + (u_top - u_bottom) * p.y;
    gl_Position = vec4(p * 2.0 - 1.0, 1.0, 1.0);
}
