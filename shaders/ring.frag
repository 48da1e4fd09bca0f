#version 330 core
// Anti-aliased ring between u_inner (fraction of the outer radius) and 1.
in vec2 v_uv;
uniform float u_inner;
uniform vec4 u_color;
out vec4 f_color;
void main() {
    float r = length(v_uv);
    float aa = fwidth(r);
    float a = smoothstep(u_inner - aa, u_inner + aa, r) * (1.0 - smoothstep(1.0 - 2.0 * aa, 1.0, r));
    if (a <= 0.0) discard;
    f_color = vec4(u_color.rgb, u_color.a * a);
}
