// The web client's protocol codec (client/web/js/protocol.js) against the
// spec's byte layouts and check values (PROTOCOL.md sections 5 and 6). Runs
// in Node: the module has no DOM dependency.

import assert from 'node:assert/strict';
import {createHash} from 'node:crypto';
import {test} from 'node:test';

import {buildUploadChunk, crc32, FrameFlags, messages, parseFrame, ProtocolError, toBase64} from '../../client/web/js/protocol.js';
import {sha256HexOfBytes} from '../../client/web/js/sha256.js';

function frame({
    width = 2,
    height = 1,
    encoding = 0,
    flags = FrameFlags.FINAL,
    payload = new Uint8Array(8),
    headerSize = 48,
    magic = 'OBSF',
    version = 1,
    length
} = {}) {
    const buf = new ArrayBuffer(length ?? headerSize + payload.length);
    const v = new DataView(buf);
    [...magic].forEach((c, i) => v.setUint8(i, c.charCodeAt(0)));
    v.setUint16(4, version, true);
    v.setUint16(6, headerSize, true);
    v.setUint32(8, 7, true);
    v.setUint32(12, 42, true);
    v.setUint32(16, width, true);
    v.setUint32(20, height, true);
    v.setUint8(24, encoding);
    v.setUint8(25, flags);
    v.setUint16(26, 3, true);
    v.setUint32(28, 1500, true);
    v.setUint32(32, 250, true);
    v.setUint32(36, 0xdeadbeef, true);
    v.setUint32(40, payload.length, true);
    v.setUint16(44, 8, true);
    new Uint8Array(buf).set(
        payload.subarray(0, Math.max(0, buf.byteLength - headerSize)), headerSize);
    return buf;
}

test('frame header fields are read little-endian at their offsets', () => {
    const payload = Uint8Array.from([1, 2, 3, 4, 5, 6, 7, 8]);
    const {header, payload: p} = parseFrame(frame({payload}));
    assert.deepEqual(
        {
            frameId: header.frameId,
            inputSeq: header.inputSeq,
            width: header.width,
            height: header.height,
            encoding: header.encoding,
            pass: header.pass,
            renderUs: header.renderUs,
            encodeUs: header.encodeUs,
            checksum: header.checksum,
            passCount: header.passCount
        },
        {
            frameId: 7,
            inputSeq: 42,
            width: 2,
            height: 1,
            encoding: 'raw',
            pass: 3,
            renderUs: 1500,
            encodeUs: 250,
            checksum: 0xdeadbeef,
            passCount: 8
        },
    );
    assert.deepEqual([...p], [...payload]);
});

test('a longer header is skipped (later versions append fields)', () => {
    const {payload} =
        parseFrame(frame({headerSize: 56, payload: Uint8Array.from([9, 9, 9, 9, 8, 8, 8, 8])}));
    assert.deepEqual([...payload], [9, 9, 9, 9, 8, 8, 8, 8]);
});

test('frames the spec tells decoders to refuse are refused', () => {
    const refuses = (buf, field) => assert.throws(
        () => parseFrame(buf), (e) => e instanceof ProtocolError && e.field === field);
    refuses(frame({magic: 'XBSF'}), 'magic');
    refuses(frame({version: 2}), 'version');
    refuses(frame({width: 0}), 'width');
    refuses(frame({encoding: 7}), 'encoding');
    refuses(frame({length: 48 + 4}), 'payload_size');  // truncated
    refuses(frame({width: 3}), 'payload_size');        // raw size mismatch
    refuses(frame({encoding: 1, flags: FrameFlags.CHECKSUM}), 'flags');
    assert.throws(() => parseFrame(new ArrayBuffer(20)), ProtocolError);
});

test('h264 frames: encoding 3, the keyframe flag, no checksum; hello lists encodings', () => {
    const {header} = parseFrame(frame({encoding: 3, flags: FrameFlags.INTERACTIVE | FrameFlags.KEYFRAME}));
    assert.equal(header.encoding, 'h264');
    assert.equal(FrameFlags.KEYFRAME, 64);  // bit 6 (bit 5 is annotated)
    assert.ok(header.flags & FrameFlags.KEYFRAME);
    assert.throws(() => parseFrame(frame({encoding: 3, flags: FrameFlags.CHECKSUM})),
                  (e) => e instanceof ProtocolError && e.field === 'flags');
    assert.throws(() => parseFrame(frame({encoding: 4})),
                  (e) => e instanceof ProtocolError && e.field === 'encoding');
    assert.deepEqual(messages.hello('w', ['h264', 'jpeg']).encodings, ['h264', 'jpeg']);
    assert.equal('encodings' in messages.hello('w'), false, 'an older hello has none');
    assert.deepEqual(messages.requestKeyframe(), {type: 'request_keyframe'});
});

test('upload chunk header layout', () => {
    const data = Uint8Array.from([0xaa, 0xbb, 0xcc]);
    const buf = new Uint8Array(buildUploadChunk(11, 7, 2 ** 33 + 5, data));
    const v = new DataView(buf.buffer);
    assert.equal(String.fromCharCode(...buf.subarray(0, 4)), 'OBSU');
    assert.equal(v.getUint16(4, true), 1);
    assert.equal(v.getUint16(6, true), 32);
    assert.equal(v.getUint32(8, true), 11);
    assert.equal(v.getUint32(12, true), 7);
    assert.equal(v.getBigUint64(16, true), 2n ** 33n + 5n);
    assert.equal(v.getUint32(24, true), 3);
    assert.deepEqual([...buf.subarray(32)], [0xaa, 0xbb, 0xcc]);
    assert.equal(buf.length, 35);
});

test('crc32, base64 and the fallback sha256 match their references', () => {
    assert.equal(crc32(new TextEncoder().encode('123456789')), 0xcbf43926);
    assert.equal(toBase64(Uint8Array.from([0, 1, 2, 253, 254, 255])), 'AAEC/f7/');
    for (const n of [0, 3, 55, 56, 64, 65, 1000]) {
        const bytes = Uint8Array.from({length: n}, (_, i) => (i * 31 + 7) & 255);
        assert.equal(
            sha256HexOfBytes(bytes), createHash('sha256').update(bytes).digest('hex'),
            `length ${n}`);
    }
});

test('set_overlays, screenshot {annotate} and the annotated flag (PROTOCOL.md 4.1, 5)', () => {
    assert.deepEqual(messages.setOverlays(true), {type: 'set_overlays', slice_planes: true});
    assert.deepEqual(messages.setOverlays(false), {type: 'set_overlays', slice_planes: false});
    assert.deepEqual(messages.screenshot(), {type: 'screenshot'});
    assert.deepEqual(messages.screenshot(true), {type: 'screenshot', annotate: true});
    assert.equal(FrameFlags.ANNOTATED, 32);
    const flags = FrameFlags.FINAL | FrameFlags.SCREENSHOT | FrameFlags.ANNOTATED;
    const {header} = parseFrame(frame({encoding: 2, flags, payload: new Uint8Array(5)}));
    assert.equal(header.flags & FrameFlags.ANNOTATED, FrameFlags.ANNOTATED);
});
