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
#define BINDING_DENSITY_SAT 8
#define BINDING_AO_TRANSFER_FUNCTION 9
#define BINDING_VOM_COLOR 10
#define BINDING_VOM_SAT 11
#define BINDING_VOM_RAY_DEPTH 12
#define IMAGE_SAT 4
#define IMAGE_VOM_SAT 5
#define IMAGE_VOM_RAY_DEPTH 6
#define BINDING_VAO_OPACITY 24
#define BINDING_VAO_COLOR 25
#define BINDING_VAO_AO 26
#define IMAGE_VAO_OUT 12
#define BINDING_LIGHTVOL 20
#define BINDING_LIGHTVOL_TF 21
#define BINDING_LIGHTVOL_PREVIOUS 22
#define IMAGE_LIGHTVOL 7
