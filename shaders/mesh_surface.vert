#version 450 core
// Scene meshes into the surface buffer (server/render/mesh/MeshRasterPass.cpp):
// positions in mesh coordinates, moved into the volume's local frame (mm).
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;  // flat, per triangle

uniform mat4 uModel;          // mesh -> volume local frame
uniform mat4 uNormalMatrix;   // inverse transpose of uModel's linear part
uniform mat4 uViewProjection;

out vec3 vLocal;
out vec3 vNormal;

void main() {
    vec4 local = uModel * vec4(aPosition, 1.0);
    vLocal = local.xyz;
    vNormal = mat3(uNormalMatrix) * aNormal;
    gl_Position = uViewProjection * local;
}
