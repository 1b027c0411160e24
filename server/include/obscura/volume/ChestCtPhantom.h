#pragma once
// A procedural chest CT in Hounsfield units, so the server's first view is a
// CT worth opening without any data files: skin and fat over soft tissue,
// two lungs, the heart, the descending aorta, the spine (vertebral bodies
// with a cortical shell, discs, posterior elements, the spinal canal), eleven
// pairs of ribs with costal cartilage, the sternum and the clavicles.
// Deterministic (no noise) and cheap: a few signed distances per voxel.
#include "obscura/volume/Volume.h"

namespace obscura {

// Typical Hounsfield values of its tissues (Kalender, "Computed
// Tomography", 3rd ed., Fig. 1.4 ranges; one value per tissue).
struct ChestCtValues {
    static constexpr int AIR = -1000;
    static constexpr int LUNG = -850;
    static constexpr int FAT = -100;
    static constexpr int CSF = 10;
    static constexpr int SOFT_TISSUE = 40;
    static constexpr int BLOOD = 45;
    static constexpr int DISC = 80;
    static constexpr int CARTILAGE = 120;
    static constexpr int CONTRAST_BLOOD = 180;  // the aorta, as after a contrast bolus
    static constexpr int CANCELLOUS_BONE = 300;
    static constexpr int CORTICAL_BONE = 1200;
};

// int16 HU, `size` voxels left-right and feet-head, 0.7 * size front-back,
// covering 340 x 240 x 340 mm (isotropic spacing 340/size mm). Index axes
// as a DICOM axial series (LPS, identity direction): x from the patient's
// right to left, y from front to back, z from feet to head (up in the
// default view). Modality "CT". size in 16..512.
Volume makeChestCtPhantom(int size = 128);

}  // namespace obscura
