// reference-bleed (docs/methods/reference-bleed.md): the environment
// entries lhist_shade.glsl shades with, (E_env.rgb, O_env) per voxel and
// hemisphere gathered directly (server/render/reference/BleedEnvironment.h)
// instead of looked up through cluster ids. Included by lhist_shade.glsl
// with LHIST_ENVIRONMENT_VOLUMES; the two volumes take the texture units of
// the ids and the table they replace. No glow: it is lhist's extension,
// not an environment term.
#ifdef LHIST_GLOW
#error "reference-bleed has no glow"
#endif
layout(binding = BINDING_LHIST_IDS) uniform sampler3D uReferenceBleedForward;
layout(binding = BINDING_LHIST_TABLE) uniform sampler3D uReferenceBleedBackward;

vec4 referenceBleedForward(ivec3 voxel) { return texelFetch(uReferenceBleedForward, voxel, 0); }

vec4 referenceBleedBackward(ivec3 voxel) { return texelFetch(uReferenceBleedBackward, voxel, 0); }
