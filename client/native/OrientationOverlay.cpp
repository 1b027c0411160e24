#include "OrientationOverlay.h"

#include <algorithm>

#include <imgui.h>

namespace obscura::native {
namespace {

ImU32 faceColour(char label, double facing) {
    const int alpha = static_cast<int>(90 + 130 * facing);
    switch (label) {
        case 'L':
        case 'R':
            return IM_COL32(192, 80, 77, alpha);
        case 'A':
        case 'P':
            return IM_COL32(79, 129, 189, alpha);
        default:
            return IM_COL32(155, 187, 89, alpha);
    }
}

void drawCube(ImDrawList& list, ImVec2 centre, float halfSize, const Mat3d& m) {
    // Screen y grows downwards in ImGui, upwards in the cube's frame.
    const auto at = [&](const std::array<double, 2>& p) {
        return ImVec2(centre.x + halfSize * static_cast<float>(p[0]),
                      centre.y - halfSize * static_cast<float>(p[1]));
    };
    for (const CubeFace& face : visibleFaces(m)) {
        ImVec2 corners[4];
        for (std::size_t i = 0; i < 4; ++i) corners[i] = at(face.corners[i]);
        list.AddConvexPolyFilled(corners, 4, faceColour(face.label, face.facing));
        list.AddPolyline(corners, 4, IM_COL32(235, 235, 235, 255), ImDrawFlags_Closed, 1.0f);
        if (face.facing < 0.25) continue;  // too oblique for a legible letter
        const char text[2] = {face.label, '\0'};
        const ImVec2 size = ImGui::CalcTextSize(text);
        const ImVec2 c = at(face.centre);
        list.AddText(ImVec2(c.x - 0.5f * size.x, c.y - 0.5f * size.y), IM_COL32_WHITE, text);
    }
}

void drawEdgeLabels(ImDrawList& list, float x, float y, float width, float height,
                    const Orientation& o) {
    const ImU32 yellow = IM_COL32(255, 255, 0, 255);
    const auto put = [&](const std::string& text, float px, float py, float ax, float ay) {
        const ImVec2 size = ImGui::CalcTextSize(text.c_str());
        list.AddText(ImVec2(px - ax * size.x, py - ay * size.y), yellow, text.c_str());
    };
    const float pad = 4.0f;
    put(o.edges[0], x + pad, y + 0.5f * height, 0.0f, 0.5f);
    put(o.edges[1], x + width - pad, y + 0.5f * height, 1.0f, 0.5f);
    put(o.edges[2], x + 0.5f * width, y + pad, 0.5f, 0.0f);
    put(o.edges[3], x + 0.5f * width, y + height - pad, 0.5f, 1.0f);
}

}  // namespace

void drawOrientationOverlay(ImDrawList& list, float x, float y, float width, float height,
                            const Mat3d& screenFromPatient) {
    const float side = std::clamp(0.18f * std::min(width, height), 40.0f, 110.0f);
    // The cube's projection spans at most sqrt(3) of its half size each way.
    const float halfSize = side / (2.0f * 1.75f);
    drawCube(list, ImVec2(x + 6.0f + 0.5f * side, y + height - 6.0f - 0.5f * side), halfSize,
             screenFromPatient);
    drawEdgeLabels(list, x, y, width, height, orientationOf(screenFromPatient));
}

}  // namespace obscura::native
