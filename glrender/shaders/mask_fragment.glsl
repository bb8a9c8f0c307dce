in float facing;
void main() {
  if (facing > 0.0) discard;
}
