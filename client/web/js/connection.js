// One WebSocket session with the server: handshake (hello, auth), seq
// numbering, reconnect with exponential backoff and session resume. Resume
// works because every render input is a complete state ("latest wins"): after
// a reconnect the application re-sends its last state (the 'ready' event).

import {messages, PROTOCOL_VERSION, RENDER_INPUTS} from './protocol.js';

const CLIENT_NAME = 'obscura-web/1';

export class Connection extends EventTarget {
    // url: ws(s) URL of /ws. token(): returns the auth token or '' (may prompt).
    constructor(url, {token = () => '', minBackoffMs = 500, maxBackoffMs = 15000} = {}) {
        super();
        this.encodings = [];  // hello.encodings: set before connect() (video support)
        this.url = url;
        this.token = token;
        this.minBackoffMs = minBackoffMs;
        this.maxBackoffMs = maxBackoffMs;
        this.backoffMs = minBackoffMs;
        this.seq = 0;
        this.lastRenderSeq = 0;      // seq of the newest render input sent
        this.sendTimes = new Map();  // render input seq -> performance.now()
        this.welcome = null;
        this.state = 'idle';  // idle | connecting | handshake | ready | waiting | closed
        this.ws = null;
        this.retryTimer = null;
        this.closedByUser = false;
        this.attempts = 0;
        this.epoch = 0;  // counts sockets: frame ids and seqs restart with each
    }

    connect() {
        this.closedByUser = false;
        clearTimeout(this.retryTimer);
        this.setState('connecting');
        let ws;
        try {
            ws = new WebSocket(this.url);
        } catch (e) {
            this.emit('failure', {message: `cannot open ${this.url}: ${e.message}`});
            return this.scheduleRetry();
        }
        ws.binaryType = 'arraybuffer';
        this.ws = ws;
        ++this.epoch;
        ws.onopen = () => {
            this.setState('handshake');
            this.seq = 0;
            this.sendTimes.clear();
            this.send(messages.hello(CLIENT_NAME, this.encodings));
        };
        ws.onmessage = (event) => this.onMessage(event.data);
        ws.onclose = (event) => {
            if (this.ws !== ws) return;
            this.ws = null;
            const why = event.reason ? `: ${event.reason}` : '';
            this.emit('closed', {code: event.code, reason: event.reason});
            if (this.closedByUser) return this.setState('closed');
            this.emit('failure', {message: `connection lost (code ${event.code}${why})`});
            this.scheduleRetry();
        };
        ws.onerror = () => {};  // onclose follows with the details
    }

    close(reason = 'user') {
        this.closedByUser = true;
        clearTimeout(this.retryTimer);
        if (this.ws && this.ws.readyState === WebSocket.OPEN) this.send(messages.bye(reason));
        this.ws?.close(1000, reason);
        this.setState('closed');
    }

    // Test hook and reconnect button: drop the socket as a network failure would.
    dropForTest() { this.ws?.close(4000, 'dropped by client'); }

    scheduleRetry() {
        const delay = this.backoffMs;
        this.backoffMs = Math.min(this.maxBackoffMs, this.backoffMs * 2);
        ++this.attempts;
        this.setState('waiting', {retryInMs: delay});
        this.retryTimer = setTimeout(() => this.connect(), delay);
    }

    retryNow() {
        if (this.state === 'waiting') {
            clearTimeout(this.retryTimer);
            this.connect();
        }
    }

    get isReady() { return this.state === 'ready' && this.ws?.readyState === WebSocket.OPEN; }

    // Sends a JSON control message, numbering it; returns its seq or 0 when the
    // socket is not open (the state is re-sent on the next 'ready').
    send(message) {
        if (!this.ws || this.ws.readyState !== WebSocket.OPEN) return 0;
        const seq = ++this.seq;
        const text = JSON.stringify({...message, seq});
        this.ws.send(text);
        if (RENDER_INPUTS.has(message.type)) {
            this.lastRenderSeq = seq;
            this.sendTimes.set(seq, performance.now());
            if (this.sendTimes.size > 512)
                this.sendTimes.delete(this.sendTimes.keys().next().value);
        }
        this.emit('sent', {message: {...message, seq}});
        return seq;
    }

    // Binary message built with the next seq (OBSU chunks carry it inside).
    sendBinary(build) {
        if (!this.ws || this.ws.readyState !== WebSocket.OPEN) return 0;
        const seq = ++this.seq;
        this.ws.send(build(seq));
        return seq;
    }

    get bufferedAmount() { return this.ws?.bufferedAmount ?? 0; }

    // Time the render input `seq` was sent, for input-to-frame latency.
    takeSendTime(seq) {
        const t = this.sendTimes.get(seq);
        if (t !== undefined) this.sendTimes.delete(seq);
        return t;
    }

    onMessage(data) {
        if (data instanceof ArrayBuffer)
            return this.emit('frame', {buffer: data, epoch: this.epoch});
        let message;
        try {
            message = JSON.parse(data);
        } catch {
            return this.emit('failure', {message: 'server sent a message that is not JSON'});
        }
        if (!message || typeof message.type !== 'string')
            return this.emit('failure', {message: 'server sent a message without a type'});
        switch (message.type) {
            case 'welcome':
                return this.onWelcome(message);
            case 'auth_ok':
                return this.becomeReady();
            case 'bye':
                this.emit('bye', message);
                return;
            default:
                this.emit('message', {message});
                this.emit(message.type, {message});
        }
    }

    async onWelcome(welcome) {
        if (welcome.protocol_version !== PROTOCOL_VERSION) {
            this.emit('failure', {
                message: `server chose protocol version ${
                    welcome.protocol_version}, this client speaks ${PROTOCOL_VERSION}`,
                fatal: true
            });
            return this.close('unsupported_version');
        }
        this.welcome = welcome;
        this.emit('welcome', {welcome});
        if (welcome.auth_required) {
            const token = await this.token();
            if (!token) {
                this.emit('failure', {message: 'the server requires a token', fatal: true});
                return;
            }
            this.send(messages.auth(token));
            return;  // ready on auth_ok; a refusal arrives as an error (unauthorized)
        }
        this.becomeReady();
    }

    becomeReady() {
        this.backoffMs = this.minBackoffMs;
        const resumed = this.attempts > 0;
        this.attempts = 0;
        this.setState('ready');
        this.emit('ready', {welcome: this.welcome, resumed});
    }

    setState(state, detail = {}) {
        this.state = state;
        this.emit('state', {state, ...detail});
    }

    emit(type, detail) { this.dispatchEvent(new CustomEvent(type, {detail})); }
}
