#version 330 core
// Copies (and, for a smaller texture, filters up) an image onto the bound framebuffer.
uniform sampler2D u_image;
in vec2 v_uv;
out vec4 f_color;
void main() {
    f_color = vec4(texture(u_image, v_uv).rgb, 1.0);
}
