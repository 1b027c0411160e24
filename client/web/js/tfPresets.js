// Transfer-function presets. Points are [x, sRGB hex, opacity] with x in
// [0, 1] across the preset's window. CT presets carry their window in
// Hounsfield units (level = centre, width), used when the dataset's range is
// in HU; otherwise, and for the other presets, points span the whole range.

export const TF_PRESETS = [
    {
        id: 'ct-bone',
        label: 'CT bone',
        ct: true,
        window: {level: 500, width: 1600},
        points: [
            [0, '#000000', 0], [0.2, '#7a3b22', 0], [0.35, '#d9ad80', 0.3], [0.6, '#f2e2c8', 0.75],
            [1, '#ffffff', 0.9]
        ],
    },
    {
        id: 'ct-soft-tissue',
        label: 'CT soft tissue',
        ct: true,
        window: {level: 40, width: 400},
        points: [
            [0, '#000000', 0], [0.35, '#8c2d1e', 0], [0.5, '#d06a4c', 0.15],
            [0.75, '#f0bd9a', 0.45], [1, '#ffffff', 0.7]
        ],
    },
    {
        id: 'ct-lung',
        label: 'CT lung',
        ct: true,
        window: {level: -600, width: 1500},
        points: [
            [0, '#000000', 0], [0.15, '#4a2626', 0], [0.3, '#d39a8a', 0.12], [0.5, '#ead2c4', 0.05],
            [1, '#ffffff', 0]
        ],
    },
    {
        id: 'ct-angio',
        label: 'CT angiography',
        ct: true,
        window: {level: 300, width: 600},
        points: [
            [0, '#000000', 0], [0.4, '#8a0f0f', 0], [0.55, '#e0402a', 0.4], [0.8, '#ffd0a0', 0.8],
            [1, '#ffffff', 0.9]
        ],
    },
    {id: 'ramp', label: 'Grey ramp', points: [[0, '#000000', 0], [1, '#ffffff', 1]]},
    {
        id: 'fire',
        label: 'Fire',
        points: [
            [0, '#000000', 0], [0.3, '#800000', 0.05], [0.6, '#ff6000', 0.4],
            [0.85, '#ffd040', 0.8], [1, '#ffffff', 1]
        ],
    },
    {
        id: 'rainbow',
        label: 'Rainbow',
        points: [
            [0, '#3040ff', 0], [0.25, '#20c0ff', 0.2], [0.5, '#30ff60', 0.4],
            [0.75, '#ffd020', 0.7], [1, '#ff3020', 1]
        ],
    },
    {
        id: 'mri',
        label: 'MRI tissue',
        points: [
            [0, '#000000', 0], [0.15, '#402a20', 0], [0.4, '#c89478', 0.25], [0.7, '#f4dcc8', 0.6],
            [1, '#ffffff', 0.85]
        ],
    },
    {
        id: 'isosurface',
        label: 'Iso step at 50%',
        points: [[0, '#000000', 0], [0.5, '#000000', 0], [0.5, '#e8d8c0', 1], [1, '#ffffff', 1]],
    },
];
