#version 450 core
layout(location = 0) in vec3 centre;
layout(location = 1) in vec3 normal;
layout(location = 2) in float radius;
layout(location = 3) in vec4 colour;
layout(location = 4) in int object;
layout(location = 5) in uint pass;
// Unmade disks (ViewDisks::unmade): one instance a point of the draw's set, `point` its index
// in the point set, whose position, normal, halftone radius and tone the shader reads from
// storage buffers holding the points from `first_point` on (`unmade` 1, or 2 for the halftone
// radius; 0: a made disk, from its attributes). The disk sits `shift` mm along the normal;
// with `shade`, its colour is the occluder's under Shading `shade` - 1 at L = n . light
// (PointDisks), its linear value times the tone (with `toned`).
layout(location = 6) in uint point;
layout(std430, binding = 0) readonly buffer Positions { float point_position[]; };
layout(std430, binding = 1) readonly buffer Normals { float point_normal[]; };
layout(std430, binding = 2) readonly buffer Radii { float point_radius[]; };
layout(std430, binding = 3) readonly buffer Tones { float point_tone[]; };
uniform uint first_point;
uniform int unmade;
uniform float shift;
uniform int shade;
uniform int toned;
uniform vec3 light;
uniform sampler1D scale;
uniform vec3 diffuse;
uniform float ambient;
uniform float alpha;
