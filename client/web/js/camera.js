// Orbit camera state and its math: azimuth/elevation/distance around a
// target, as set_camera's orbit form. Interaction lives in cameraControls.js.

const DEG = Math.PI / 180;

export class OrbitCamera {
    constructor() {
        this.radius = 1;  // bounding radius of the dataset, world units (mm)
        this.reset();
    }

    // The server's default view of a freshly opened dataset.
    reset() {
        this.azimuth = 30;
        this.elevation = 20;
        this.distance = 2.6 * this.radius;
        this.target = [0, 0, 0];
        this.projection = 'perspective';
        this.fov = 45;
    }

    setBoundingRadius(radius) { this.radius = radius > 0 && Number.isFinite(radius) ? radius : 1; }

    orbit(dAzimuthDeg, dElevationDeg) {
        let az = this.azimuth + dAzimuthDeg;
        az = ((((az + 180) % 360) + 360) % 360) - 180;  // keep it in [-180, 180)
        this.azimuth = az;
        // Stop short of the poles, where the server switches the up vector.
        this.elevation = Math.max(-89, Math.min(89, this.elevation + dElevationDeg));
    }

    zoom(factor) {
        this.distance =
            Math.max(this.radius * 0.05, Math.min(this.radius * 50, this.distance * factor));
    }

    // Camera basis in world space: right and up of the image plane.
    basis() {
        const az = this.azimuth * DEG;
        const el = this.elevation * DEG;
        const back = [Math.cos(el) * Math.sin(az), Math.sin(el), Math.cos(el) * Math.cos(az)];
        const right = [Math.cos(az), 0, -Math.sin(az)];
        const up = [
            back[1] * right[2] - back[2] * right[1], back[2] * right[0] - back[0] * right[2],
            back[0] * right[1] - back[1] * right[0]
        ];
        return {back, right, up};
    }

    // Moves the target by a drag of (dx, dy) pixels on a viewport of height h,
    // so the point under the cursor follows it.
    pan(dxPixels, dyPixels, viewportHeight) {
        const worldPerPixel =
            (2 * this.distance * Math.tan((this.fov * DEG) / 2)) / Math.max(1, viewportHeight);
        const {right, up} = this.basis();
        const limit = (v) => Math.max(-1e6, Math.min(1e6, v));
        this.target = this.target.map(
            (t, i) =>
                limit(t - right[i] * dxPixels * worldPerPixel + up[i] * dyPixels * worldPerPixel));
    }

    toggleProjection() {
        this.projection = this.projection === 'perspective' ? 'orthographic' : 'perspective';
    }

    toOrbit() {
        return {
            azimuth: round(this.azimuth),
            elevation: round(this.elevation),
            distance: round(this.distance),
            target: this.target.map(round),
        };
    }
}

function round(v) { return Math.round(v * 1e4) / 1e4; }
