// SHA-256 of a File for upload_begin. crypto.subtle does it natively but only
// in a secure context (https or localhost); elsewhere an incremental
// implementation (FIPS 180-4) reads the file in slices, so a plain-http
// remote server can still take uploads.

const K = new Uint32Array([
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2,
]);

function toHex(bytes) { return [...bytes].map((b) => b.toString(16).padStart(2, '0')).join(''); }

class Sha256 {
    constructor() {
        this.h = new Uint32Array([
            0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab,
            0x5be0cd19
        ]);
        this.w = new Uint32Array(64);
        this.tail = new Uint8Array(64);
        this.tailLength = 0;
        this.length = 0;
    }

    block(bytes, offset) {
        const w = this.w;
        for (let i = 0; i < 16; ++i) {
            const o = offset + i * 4;
            w[i] = (bytes[o] << 24) | (bytes[o + 1] << 16) | (bytes[o + 2] << 8) | bytes[o + 3];
        }
        for (let i = 16; i < 64; ++i) {
            const a = w[i - 15];
            const b = w[i - 2];
            const s0 = ((a >>> 7) | (a << 25)) ^ ((a >>> 18) | (a << 14)) ^ (a >>> 3);
            const s1 = ((b >>> 17) | (b << 15)) ^ ((b >>> 19) | (b << 13)) ^ (b >>> 10);
            w[i] = (w[i - 16] + s0 + w[i - 7] + s1) | 0;
        }
        let [a, b, c, d, e, f, g, h] = this.h;
        for (let i = 0; i < 64; ++i) {
            const S1 = ((e >>> 6) | (e << 26)) ^ ((e >>> 11) | (e << 21)) ^ ((e >>> 25) | (e << 7));
            const t1 = (h + S1 + ((e & f) ^ (~e & g)) + K[i] + w[i]) | 0;
            const S0 =
                ((a >>> 2) | (a << 30)) ^ ((a >>> 13) | (a << 19)) ^ ((a >>> 22) | (a << 10));
            const t2 = (S0 + ((a & b) ^ (a & c) ^ (b & c))) | 0;
            h = g;
            g = f;
            f = e;
            e = (d + t1) | 0;
            d = c;
            c = b;
            b = a;
            a = (t1 + t2) | 0;
        }
        const H = this.h;
        H[0] += a;
        H[1] += b;
        H[2] += c;
        H[3] += d;
        H[4] += e;
        H[5] += f;
        H[6] += g;
        H[7] += h;
    }

    update(bytes) {
        this.length += bytes.length;
        let i = 0;
        if (this.tailLength) {
            const take = Math.min(64 - this.tailLength, bytes.length);
            this.tail.set(bytes.subarray(0, take), this.tailLength);
            this.tailLength += take;
            i = take;
            if (this.tailLength < 64) return;
            this.block(this.tail, 0);
            this.tailLength = 0;
        }
        for (; i + 64 <= bytes.length; i += 64) this.block(bytes, i);
        this.tail.set(bytes.subarray(i), 0);
        this.tailLength = bytes.length - i;
    }

    digest() {
        const bits = this.length * 8;
        const pad = new Uint8Array(((this.tailLength + 9 + 63) & ~63) - this.tailLength);
        pad[0] = 0x80;
        const v = new DataView(pad.buffer);
        v.setUint32(pad.length - 8, Math.floor(bits / 2 ** 32));
        v.setUint32(pad.length - 4, bits >>> 0);
        this.length -= pad.length;  // padding is not message length
        this.update(pad);
        const out = new Uint8Array(32);
        const ov = new DataView(out.buffer);
        this.h.forEach((x, i) => ov.setUint32(i * 4, x));
        return out;
    }
}

// Hex SHA-256 of a Blob; onProgress(fraction) while reading.
export async function sha256Hex(blob, onProgress = () => {}) {
    if (globalThis.crypto?.subtle) {
        const digest = await crypto.subtle.digest('SHA-256', await blob.arrayBuffer());
        onProgress(1);
        return toHex(new Uint8Array(digest));
    }
    const hash = new Sha256();
    const slice = 4 << 20;
    for (let offset = 0; offset < blob.size; offset += slice) {
        hash.update(new Uint8Array(await blob.slice(offset, offset + slice).arrayBuffer()));
        onProgress(Math.min(1, (offset + slice) / blob.size));
    }
    return toHex(hash.digest());
}

// Exported for the tests, which check it against crypto.subtle.
export function sha256HexOfBytes(bytes) {
    const hash = new Sha256();
    hash.update(bytes);
    return toHex(hash.digest());
}
