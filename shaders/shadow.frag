#version 330 core
// Gaussian blob of darkness, blended over the backdrop.
in vec2 v_uv;
uniform float u_strength;
out vec4 f_color;
void main() {
    float r2 = dot(v_uv, v_uv) * 2.56;   // (1.6 * |uv|)^2: 1 at the nominal radius
    f_color = vec4(0.0, 0.0, 0.0, u_strength * exp(-2.2 * r2));
}
