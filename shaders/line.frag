#version 330 core
// Dashed line: u_dash is the dash period in the units of in_along.
in float v_along;
uniform vec4 u_color;
uniform float u_dash;
out vec4 f_color;
void main() {
    if (fract(v_along / u_dash) > 0.55) discard;
    f_color = u_color;
}
