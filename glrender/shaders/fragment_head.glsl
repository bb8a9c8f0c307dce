#version 450 core
layout(location = 0) out vec4 frag;
layout(location = 1) out vec4 coverage;
layout(location = 2) out uint depth_bits;
layout(location = 3) out uint object_id;
void write(vec4 colour, uint pass_index, float eye_depth, uint id) {
  frag = colour;
  coverage = vec4(pass_index == 0u ? 1.0 : 0.0, pass_index == 1u ? 1.0 : 0.0,
                  pass_index == 2u ? 1.0 : 0.0, 0.0);
  depth_bits = floatBitsToUint(eye_depth);
  object_id = id;
}
