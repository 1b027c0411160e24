#pragma once
// C++ view of the texture/image units, from the same file the shaders include.
#include "common_bindings.glsl"
