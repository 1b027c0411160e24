// Texture and image units shared by C++ and GLSL: the single source of truth
// (STYLE.md 11). C++ includes this file too, so keep it to #define lines.
#define BINDING_VOLUME 0
#define BINDING_TRANSFER_FUNCTION 1
#define BINDING_OCCUPANCY 2
#define BINDING_GRADIENT 3
#define IMAGE_GRADIENT_OUT 0
#define BINDING_EXTINCTION 4
#define IMAGE_ACCUM_MEAN 1
#define IMAGE_ACCUM_M2 2
