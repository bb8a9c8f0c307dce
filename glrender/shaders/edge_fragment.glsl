noperspective in float eye_depth;
uniform vec4 colour;
uniform int object;
void main() { write(colour, 1u, eye_depth, uint(object + 1)); }
