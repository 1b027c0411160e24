// Wire codec of the Obscura protocol (protocol/PROTOCOL.md): the 48-byte OBSF
// frame header, the 32-byte OBSU upload chunk header, CRC-32 and builders for
// the JSON control messages. Pure functions, no DOM and no socket, so every
// other module speaks the protocol through this one file.

export const PROTOCOL_VERSION = 1;
export const MIN_PROTOCOL_VERSION = 1;
export const FRAME_HEADER_SIZE = 48;
// With view_id (frames of slice views, PROTOCOL.md 4.3).
export const FRAME_HEADER_VIEWS_SIZE = 52;
export const UPLOAD_HEADER_SIZE = 32;

export const FrameFlags = Object.freeze({
    INTERACTIVE: 1 << 0,
    FINAL: 1 << 1,
    PROGRESSIVE: 1 << 2,
    CHECKSUM: 1 << 3,
    SCREENSHOT: 1 << 4,
    ANNOTATED: 1 << 5,  // screenshot {annotate}: the annotated copy, no checksum
    KEYFRAME: 1 << 6,  // h264: an IDR access unit (PROTOCOL.md 5.1)
});

export const ENCODINGS = Object.freeze(['raw', 'jpeg', 'png', 'h264']);
const MIME_OF_ENCODING = {
    jpeg: 'image/jpeg',
    png: 'image/png'
};

// Defaults of obscura::protocol::Limits, used where welcome announces none.
export const DEFAULT_LIMITS = Object.freeze({
    max_message_bytes: 1048576,
    max_string_bytes: 4096,
    max_viewport: 8192,
    max_pixels: 67108864,
    max_upload_bytes: 1073741824,
    max_upload_chunk_bytes: 524288,
    max_volume_bytes: 4294967296,
    max_tf_points: 256,
    max_input_rate: 240,
    max_input_burst: 480,
    max_frames_in_flight: 2,
    idle_timeout_s: 300,
});

export class ProtocolError extends Error {
    constructor(code, message, field = '') {
        super(message);
        this.code = code;
        this.field = field;
    }
}

function magicIs(view, text) {
    for (let i = 0; i < 4; ++i)
        if (view.getUint8(i) !== text.charCodeAt(i)) return false;
    return true;
}

// Decodes an OBSF frame message; throws ProtocolError on anything the spec
// tells a decoder to refuse (section 5).
export function parseFrame(buffer, limits = DEFAULT_LIMITS) {
    if (!(buffer instanceof ArrayBuffer))
        throw new ProtocolError('bad_value', 'frame is not binary');
    if (buffer.byteLength < FRAME_HEADER_SIZE)
        throw new ProtocolError(
            'bad_value', `frame of ${buffer.byteLength} bytes is shorter than its header`);
    const v = new DataView(buffer);
    if (!magicIs(v, 'OBSF')) throw new ProtocolError('bad_value', 'not an OBSF frame', 'magic');
    const version = v.getUint16(4, true);
    if (version < MIN_PROTOCOL_VERSION || version > PROTOCOL_VERSION)
        throw new ProtocolError('unsupported_version', `frame version ${version}`, 'version');
    const headerSize = v.getUint16(6, true);
    if (headerSize < FRAME_HEADER_SIZE || headerSize > buffer.byteLength)
        throw new ProtocolError('bad_value', `header_size ${headerSize}`, 'header_size');
    const header = {
        version,
        headerSize,
        frameId: v.getUint32(8, true),
        inputSeq: v.getUint32(12, true),
        width: v.getUint32(16, true),
        height: v.getUint32(20, true),
        encoding: ENCODINGS[v.getUint8(24)],
        flags: v.getUint8(25),
        pass: v.getUint16(26, true),
        renderUs: v.getUint32(28, true),
        encodeUs: v.getUint32(32, true),
        checksum: v.getUint32(36, true),
        payloadSize: v.getUint32(40, true),
        passCount: v.getUint16(44, true),
        viewId: headerSize >= FRAME_HEADER_VIEWS_SIZE ? v.getUint16(48, true) : 0,
    };
    const maxViewport = limits.max_viewport ?? DEFAULT_LIMITS.max_viewport;
    const maxPixels = limits.max_pixels ?? DEFAULT_LIMITS.max_pixels;
    if (header.width < 1 || header.height < 1 || header.width > maxViewport ||
        header.height > maxViewport)
        throw new ProtocolError(
            'out_of_range', `frame size ${header.width}x${header.height}`, 'width');
    if (header.width * header.height > maxPixels)
        throw new ProtocolError('too_large', 'frame over max_pixels', 'width');
    if (header.encoding === undefined)
        throw new ProtocolError('bad_value', `unknown encoding ${v.getUint8(24)}`, 'encoding');
    if (header.payloadSize > maxPixels * 4 + (1 << 20))
        throw new ProtocolError('too_large', 'payload over the limit', 'payload_size');
    if (buffer.byteLength !== headerSize + header.payloadSize)
        throw new ProtocolError(
            'bad_value', 'message length differs from header_size + payload_size', 'payload_size');
    if (header.encoding === 'raw' && header.payloadSize !== header.width * header.height * 4)
        throw new ProtocolError(
            'bad_value', 'raw payload is not width*height*4 bytes', 'payload_size');
    if ((header.encoding === 'jpeg' || header.encoding === 'h264') &&
        header.flags & FrameFlags.CHECKSUM)
        throw new ProtocolError(
            'bad_value', `checksum flag on a ${header.encoding} frame`, 'flags');
    return {header, payload: new Uint8Array(buffer, headerSize, header.payloadSize)};
}

export function mimeOfEncoding(encoding) { return MIME_OF_ENCODING[encoding]; }

// OBSU upload chunk (section 6): header followed by the data bytes.
export function buildUploadChunk(seq, uploadId, offset, data) {
    const out = new Uint8Array(UPLOAD_HEADER_SIZE + data.byteLength);
    const v = new DataView(out.buffer);
    'OBSU'.split('').forEach((c, i) => v.setUint8(i, c.charCodeAt(0)));
    v.setUint16(4, PROTOCOL_VERSION, true);
    v.setUint16(6, UPLOAD_HEADER_SIZE, true);
    v.setUint32(8, seq >>> 0, true);
    v.setUint32(12, uploadId >>> 0, true);
    v.setBigUint64(16, BigInt(offset), true);
    v.setUint32(24, data.byteLength, true);
    v.setUint32(28, 0, true);
    out.set(data, UPLOAD_HEADER_SIZE);
    return out.buffer;
}

// CRC-32 (ISO-HDLC, as zlib's crc32()), for frame checksums.
const CRC_TABLE = (() => {
    const table = new Uint32Array(256);
    for (let n = 0; n < 256; ++n) {
        let c = n;
        for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
        table[n] = c >>> 0;
    }
    return table;
})();

export function crc32(bytes) {
    let c = 0xffffffff;
    for (let i = 0; i < bytes.length; ++i) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
    return (c ^ 0xffffffff) >>> 0;
}

// Standard padded base64 (RFC 4648 section 4) for upload_chunk's JSON form.
export function toBase64(bytes) {
    let binary = '';
    const step = 0x8000;
    for (let i = 0; i < bytes.length; i += step)
        binary += String.fromCharCode.apply(null, bytes.subarray(i, i + step));
    return btoa(binary);
}

// Control-message builders. seq is filled in by the connection when sending.
export const messages = {
    // encodings: what this page decodes; absent, the server assumes raw, jpeg, png.
    hello: (client, encodings = []) => ({
        type: 'hello',
        protocol_version: PROTOCOL_VERSION,
        min_protocol_version: MIN_PROTOCOL_VERSION,
        client,
        capabilities: ['views'],
        ...(encodings.length ? {encodings} : {}),
    }),
    requestKeyframe: () => ({type: 'request_keyframe'}),
    auth: (token) => ({type: 'auth', token}),
    listDatasets: () => ({type: 'list_datasets'}),
    listPresets: () => ({type: 'list_presets'}),
    openDataset: (datasetId) => ({type: 'open_dataset', dataset_id: datasetId}),
    setViewport: (width, height) => ({type: 'set_viewport', width, height}),
    setCamera: (orbit, projection, fov) => ({type: 'set_camera', orbit, projection, fov}),
    setLight: (light) => ({type: 'set_light', ...light}),
    setTf: (domain, points) => ({type: 'set_tf', domain, points}),
    setMethod: (name, parameters) => ({type: 'set_method', name, parameters}),
    setQuality: (quality) => ({type: 'set_quality', ...quality}),
    requestStill: () => ({type: 'request_still'}),
    screenshot: (annotate = false) =>
        (annotate ? {type: 'screenshot', annotate: true} : {type: 'screenshot'}),
    getStats: () => ({type: 'get_stats'}),
    frameAck: (frameId, viewId = 0, heldMs = 0) => ({
        type: 'frame_ack',
        frame_id: frameId,
        ...(viewId ? {view_id: viewId} : {}),
        // held_ms: decode and draw time here (bounded as the server bounds it)
        ...(heldMs > 0 ? {held_ms: Math.min(Math.round(heldMs * 10) / 10, 60000)} : {}),
    }),
    cancelTask: (taskId) => ({type: 'cancel_task', task_id: taskId}),
    uploadBegin: (name, fileName, totalSize, sha256) =>
        ({type: 'upload_begin', name, file_name: fileName, total_size: totalSize, sha256}),
    uploadChunk: (uploadId, offset, data) =>
        ({type: 'upload_chunk', upload_id: uploadId, offset, data}),
    uploadEnd: (uploadId) => ({type: 'upload_end', upload_id: uploadId}),
    bye: (reason) => ({type: 'bye', reason}),
    joinSession: (shareToken) =>
        ({type: 'join_session', share_token: shareToken, role: 'viewer'}),
    createShare: () => ({type: 'create_share'}),
    revokeShare: (shareToken) => ({type: 'revoke_share', share_token: shareToken}),
    pick: (x, y, view = '') => (view ? {type: 'pick', x, y, view} : {type: 'pick', x, y}),
    // Slice views and measurements (PROTOCOL.md 4.3).
    setView: (view) => ({type: 'set_view', ...view}),
    removeView: (view) => ({type: 'remove_view', view}),
    measure: (kind, points, id) => ({type: 'measure', kind, points, id}),
    // The 3D view's overlays (docs/mpr.md section 10).
    setOverlays: (slicePlanes) => ({type: 'set_overlays', slice_planes: !!slicePlanes}),
};

// Messages that change what is rendered: their seq is what frames reflect.
export const RENDER_INPUTS = new Set([
    'set_viewport', 'set_camera', 'set_light', 'set_tf', 'set_method', 'set_quality', 'open_dataset',
    'set_overlays'
]);

// Human-readable text of an error message.
export function describeError(error) {
    const code = error.code || 'internal';
    const field = error.field ? ` (field ${error.field})` : '';
    return `${code}: ${error.message || 'no message'}${field}`;
}
