// The lit ray casters' view of the volume (SHADING_PHONG): the gradient of f
// per voxel step along the index axes and the stored scalar, from the
// gradient volume (gradient_build.comp: rgb = gradient + 0.5, a = scalar) or,
// under GRADIENT_ON_THE_FLY, from the scalar texture by central differences
// a voxel apart (server/render/GradientSource.h). Needs uVolume and
// uValueScale.
#ifdef SHADING_PHONG
#ifdef GRADIENT_ON_THE_FLY
// Through textureVolume, so the gradient is that of the reconstruction the
// samples use; the stored volume's is the trilinear blend of voxel ones.
vec3 gradientOnTheFly(vec3 p) {
    vec3 e = 1.0 / vec3(textureSize(uVolume, 0));
    return vec3(textureVolume(uVolume, p + vec3(e.x, 0, 0)).r -
                    textureVolume(uVolume, p - vec3(e.x, 0, 0)).r,
                textureVolume(uVolume, p + vec3(0, e.y, 0)).r -
                    textureVolume(uVolume, p - vec3(0, e.y, 0)).r,
                textureVolume(uVolume, p + vec3(0, 0, e.z)).r -
                    textureVolume(uVolume, p - vec3(0, 0, e.z)).r) *
           (0.5 * uValueScale);
}
vec3 volumeGradient(vec3 p) { return gradientOnTheFly(p); }
float volumeScalar(vec3 p) { return texture(uVolume, p).r; }
#else
vec3 volumeGradient(vec3 p) { return texture(uVolume, p).rgb - 0.5; }
float volumeScalar(vec3 p) { return texture(uVolume, p).a; }
#endif
#endif
