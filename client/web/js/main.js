// The application: wires the connection, the viewer and the panels, keeps
// the session state the server renders (viewport, quality, method, transfer
// function, light, camera) and sends it coalesced, at most once per
// animation frame per message, in a fixed order. After a reconnect the same
// state is sent again (session resume).

import {OrbitCamera} from './camera.js';
import {CameraControls} from './cameraControls.js';
import {Connection} from './connection.js';
import {DatasetPanel} from './datasetPanel.js';
import {FIRST_VIEW_METHOD, loadLastSession, saveLastSession} from './lastSession.js';
import {LightWidget} from './lightWidget.js';
import {MethodPanel} from './methodPanel.js';
import {Notices} from './notices.js';
import {OrientationCube} from './orientationCube.js';
import {ProgressBar} from './progressBar.js';
import {DEFAULT_LIMITS, describeError, messages} from './protocol.js';
import {QualityPanel} from './qualityPanel.js';
import {Screenshot} from './screenshot.js';
import {editorPresets} from './serverPresets.js';
import {readSettings} from './settings.js';
import {StatsOverlay} from './statsOverlay.js';
import {TfEditor} from './tfEditor.js';
import {Uploader} from './upload.js';
import {SliceViews} from './sliceViews.js';
import {h264Supported} from './videoStream.js';
import {Viewer} from './viewer.js';
import {ViewOverlays} from './viewOverlays.js';

const SEND_ORDER = ['viewport', 'quality', 'method', 'tf', 'light', 'camera'];
const STATS_POLL_MS = 2000;
const $ = (id) => document.getElementById(id);

class App {
    constructor() {
        this.settings = readSettings();
        this.dataset = null;  // the open catalog entry
        this.opening = '';    // id being opened
        this.dirty = new Set();
        this.flushScheduled = false;
        this.viewport = {width: 0, height: 0};
        this.limits = DEFAULT_LIMITS;
        this.watching = !!this.settings.join;  // a viewer of another session
        this.last = loadLastSession();         // the previous visit's dataset, method, tf

        this.notices = new Notices($('notices'));
        this.viewer = new Viewer($('view'), $('view-status'));
        this.stats = new StatsOverlay($('stage'));
        if (!this.settings.stats) this.stats.toggle();
        this.progress = new ProgressBar(
            $('stage'), {onCancel: (id) => this.connection.send(messages.cancelTask(id))});
        this.connection = new Connection(this.settings.server, {token: () => this.askToken()});
        this.uploader = new Uploader(this.connection);
        this.screenshot = new Screenshot({
            request: () => this.dataset && this.connection.isReady &&
                this.connection.send(messages.screenshot(this.overlays.annotate)),
            onSaved: (s) => this.notices.note(`Screenshot saved: ${s.fileName}`),
            onError: (text) => this.notices.error(text),
        });

        const panel = $('panel');
        this.datasetPanel = new DatasetPanel(panel, {
            onOpen: (id) => this.open(id),
            onRefresh: () => this.connection.send(messages.listDatasets()),
            onUpload: (file, name) => this.upload(file, name),
        });
        this.methods = new MethodPanel(panel, {onChange: () => this.markDirty('method')});
        this.tf = new TfEditor(panel, {onChange: () => this.markDirty('tf')});
        this.light = new LightWidget(panel, {onChange: () => this.markDirty('light')});
        this.quality = new QualityPanel(panel, {
            onChange: () => this.markDirty('quality'),
            initial: this.settings.encoding ? {encoding: this.settings.encoding} : {}
        });

        this.camera = new OrbitCamera();
        this.controls = new CameraControls($('view'), this.camera, {
            onChange: () => this.markDirty('camera'),
            onKey: (key, e) => this.shortcut(key, e),
            onPick: (x, y) => this.pick(x, y),
        });

        // Axial, coronal and sagittal slice views beside the 3D view (sliceViews.js).
        this.slices = new SliceViews($('slices'), this.connection, this.notices);
        // Planes in the 3D view, annotated screenshots (viewOverlays.js).
        this.overlays = new ViewOverlays($('shot'), this.connection, this.notices);
        // The 3D view's orientation cube and edge labels (orientationCube.js).
        this.orientation = new OrientationCube($('stage'), this.camera, this.connection);
        this.wireConnection();
        this.wireViewer();
        this.wirePage();
        this.sizeViewport();
        // hello lists h264 only where WebCodecs decodes it (a secure context).
        h264Supported().then((video) => {
            this.h264 = video;
            this.connection.encodings = video ? ['h264', 'jpeg', 'png', 'raw'] : [];
            this.connection.connect();
        });
        setInterval(
            () => this.connection.isReady && !document.hidden &&
                this.connection.send(messages.getStats()),
            STATS_POLL_MS);
    }

    // ---- sending
    markDirty(what) {
        this.dirty.add(what);
        if (this.flushScheduled) return;
        this.flushScheduled = true;
        requestAnimationFrame(() => this.flush());
    }

    flush() {
        this.flushScheduled = false;
        if (!this.connection.isReady) return;          // re-sent in full on 'ready'
        if (this.watching) return this.dirty.clear();  // a viewer sends no render input
        for (const what of SEND_ORDER) {
            if (!this.dirty.has(what)) continue;
            this.dirty.delete(what);
            const m = this.messageFor(what);
            if (m) this.connection.send(m);
        }
        this.remember();
    }

    // Once per page (a reconnect keeps the current one): the URL's method,
    // else the last visit's with its parameters, else the first-view one.
    pickFirstMethod() {
        this.methodPicked = true;
        const url = this.settings.method && {name: this.settings.method, parameters: {}};
        const offered = (m) => m && this.methods.methods.some((x) => x.name === m.name);
        const first = [url, this.last.method, FIRST_VIEW_METHOD].find(offered);
        if (!first) return;
        this.methods.values[first.name] = {...first.parameters};
        this.methods.choose(first.name, false);
    }

    // For the next visit (lastSession.js): what this page shows now.
    remember() {
        if (!this.dataset) return;
        saveLastSession({
            dataset: this.dataset.id,
            method: this.methods.toMessage(),
            tf: {dataset: this.dataset.id, ...this.tf.saved()},
        });
    }

    messageFor(what) {
        switch (what) {
            case 'viewport':
                return messages.setViewport(this.viewport.width, this.viewport.height);
            case 'quality':
                return messages.setQuality(this.quality.toMessage());
            case 'method': {
                const m = this.methods.toMessage();
                return m && messages.setMethod(m.name, m.parameters);
            }
            case 'tf': {
                const t = this.tf.toMessage();
                return messages.setTf(t.domain, t.points);
            }
            case 'light':
                return messages.setLight(this.light.toMessage());
            case 'camera':
                return messages.setCamera(
                    this.camera.toOrbit(), this.camera.projection, this.camera.fov);
        }
        return null;
    }

    sendAll() {
        for (const what of SEND_ORDER) this.dirty.add(what);
        this.flush();
    }

    open(id) {
        if (!this.connection.isReady) return;
        this.opening = id;
        this.viewer.setStatus(`Opening ${id}…`);
        this.connection.send(messages.openDataset(id));
    }

    async upload(file, name) {
        try {
            const dataset = await this.uploader.upload(
                file, name, (f, text) => this.progress.local(f, `${text} ${Math.round(f * 100)}%`));
            this.progress.hide();
            this.notices.note(`Uploaded ${dataset?.name || name}`);
            this.connection.send(messages.listDatasets());
            if (dataset?.id) this.open(dataset.id);
        } catch (e) {
            this.progress.hide();
            this.notices.error(`Upload failed: ${e.message}`);
            throw e;
        }
    }

    async askToken() {
        const key = 'obscura-token';
        const token = this.settings.token || sessionStorage.getItem(key) ||
            window.prompt('This server needs an access token:') || '';
        if (token) sessionStorage.setItem(key, token);
        return token;
    }

    // ---- connection events
    wireConnection() {
        const c = this.connection;
        const pill = $('conn');
        c.addEventListener('state', (e) => {
            const {state, retryInMs} = e.detail;
            pill.dataset.state = state;
            const text = {
                connecting: 'connecting',
                handshake: 'handshake',
                ready: 'connected',
                waiting: `retry in ${Math.ceil(retryInMs / 1000)} s`,
                closed: 'disconnected'
            }[state] ||
                state;
            pill.textContent = text;
            $('reconnect').hidden = state !== 'waiting' && state !== 'closed';
            if (state === 'connecting')
                this.viewer.setStatus(this.viewer.hasPicture ? '' : 'Connecting to the server…');
            if (state === 'waiting' || state === 'closed') this.progress.hide();
            if (state === 'waiting')
                this.viewer.setStatus(
                    `Connection lost. Reconnecting in ${Math.ceil(retryInMs / 1000)} s…`, 'warn');
            if (state === 'closed')
                this.viewer.setStatus(
                    'Disconnected. Press Reconnect to start a new session.', 'warn');
        });
        c.addEventListener('failure', (e) => {
            this.notices.error(e.detail.message);
            if (e.detail.fatal) this.viewer.setStatus(e.detail.message, 'error');
        });
        c.addEventListener('welcome', (e) => {
            const caps = e.detail.welcome.capabilities || {};
            this.limits = {...DEFAULT_LIMITS, ...(caps.limits || {})};
            this.viewer.limits = this.limits;
            this.tf.maxPoints = this.limits.max_tf_points || DEFAULT_LIMITS.max_tf_points;
            this.methods.setMethods(caps.methods);
            this.presetsOffered = Array.isArray(caps.features) && caps.features.includes('presets');
            if (!this.methodPicked) this.pickFirstMethod();
            // Without WebCodecs h264 is not offered: the panel falls back to jpeg.
            this.quality.setEncodings((caps.encodings || []).filter((x) => x !== 'h264' || this.h264));
            this.datasetPanel.setUploadSupported(
                Array.isArray(caps.features) && caps.features.includes('upload'));
            $('server-name').textContent = e.detail.welcome.server || '';
            this.sizeViewport();
        });
        c.addEventListener('welcome', () => this.viewer.newSession(c.epoch));
        c.addEventListener('ready', (e) => {
            if (e.detail.resumed) this.notices.note('Reconnected: session resumed');
            this.notices.clearErrors();
            if (this.settings.join) {
                this.viewer.setStatus('Joining the shared session…');
                c.send(messages.joinSession(this.settings.join));
                return;
            }
            // Presets before datasets: they are here when dataset_opened names one.
            if (this.presetsOffered) c.send(messages.listPresets());
            c.send(messages.listDatasets());
            // Resume: re-open the dataset first; dataset_opened sends the state
            // (a data-domain transfer function needs the dataset open).
            if (this.dataset) return this.open(this.dataset.id);
            this.sendAll();
            this.viewer.setStatus('Loading the dataset list…');
        });
        c.addEventListener('datasets', (e) => {
            const list = e.detail.message.datasets || [];
            this.datasetPanel.setDatasets(list);
            if (this.dataset || this.opening) return;
            const wanted =
                this.settings.dataset && list.find((d) => d.id === this.settings.dataset);
            if (this.settings.dataset && !wanted)
                this.notices.error(`Dataset ${this.settings.dataset} is not in the catalog`);
            // The last visit's dataset when it is still there; else its
            // transfer function goes with it.
            const remembered = !this.settings.dataset && this.last.dataset &&
                list.find((d) => d.id === this.last.dataset);
            if (this.last.dataset && !remembered && !this.settings.dataset) {
                this.notices.note(`The last dataset, ${this.last.dataset}, is gone`);
                delete this.last.tf;
            }
            const first = wanted || remembered || list[0];
            if (first)
                this.open(first.id);
            else
                this.viewer.setStatus(
                    'The server has no datasets. Upload one in the side panel.', 'warn');
        });
        c.addEventListener('dataset_opened', (e) => {
            const m = e.detail.message;
            const dataset = m.dataset || {};
            const same = this.dataset && this.dataset.id === dataset.id;
            this.dataset = dataset;
            this.opening = '';
            this.datasetPanel.setOpened(dataset);
            if (!same) {
                const dims = Array.isArray(dataset.dims) ? dataset.dims : [1, 1, 1];
                const spacing = Array.isArray(dataset.spacing) ? dataset.spacing : [1, 1, 1];
                this.camera.setBoundingRadius(
                    0.5 * Math.hypot(...dims.map((d, i) => d * (spacing[i] || 1))));
                this.camera.reset();
                this.tf.setDataset(
                    dataset, m.histogram ?? dataset.histogram ?? null, m.preset || '');
                // Once, on the first open of the visit: the last transfer function.
                if (this.last.tf?.dataset === dataset.id) this.tf.restore(this.last.tf);
                delete this.last.tf;
            }
            // The server resets its state for a newly opened dataset: send ours.
            this.sendAll();
            $('shot').disabled = false;
            if (!this.viewer.hasPicture) this.viewer.setStatus('Rendering…');
        });
        c.addEventListener('session_joined', (e) => {
            const m = e.detail.message;
            this.watching = true;
            $('panel').inert = true;
            $('panel').classList.add('watching');
            $('shot').disabled = true;
            this.viewer.setStatus(
                this.viewer.hasPicture ? '' : 'Waiting for the owner\'s next frame…');
            this.notices.note(`Watching session ${m.session_id} (${
                m.viewers ?? '?'} viewer(s)); the owner controls the view`);
        });
        c.addEventListener('share_created', (e) => {
            const token = e.detail.message.share_token;
            const url = `${location.origin}${location.pathname}?join=${encodeURIComponent(token)}`;
            navigator.clipboard?.writeText(url).catch(() => {});
            this.notices.note(`Viewer link (copied if the browser allows): ${url}`);
        });
        c.addEventListener('viewer_event', (e) => {
            const m = e.detail.message;
            this.notices.note(`A viewer ${m.event}; ${m.viewers} watching`);
        });
        c.addEventListener('pick_result', (e) => {
            const m = e.detail.message;
            if (!m.hit) return this.notices.note('Pick: no surface under the cursor');
            const p = (m.position || []).map((v) => Number(v).toFixed(1)).join(', ');
            this.notices.note(
                `Pick: value ${m.value} at voxel [${(m.voxel || []).join(', ')}], position [${p}]`);
        });
        c.addEventListener('presets', (e) => this.tf.setPresets(editorPresets(e.detail.message)));
        c.addEventListener('progress', (e) => this.progress.task(e.detail.message));
        c.addEventListener('stats', (e) => this.stats.serverStats(e.detail.message));
        c.addEventListener('error', (e) => this.onServerError(e.detail.message));
        c.addEventListener('bye', (e) => {
            const reason = e.detail.reason || 'no reason';
            if (reason === 'idle_timeout') {
                c.closedByUser = true;  // no automatic reconnect after an idle end
                this.notices.error('The server ended the session after a long idle time.');
            } else if (reason !== 'client_bye')
                this.notices.error(`The server ended the session: ${reason}`);
        });
        c.addEventListener('frame', (e) => {
            const {buffer, epoch} = e.detail;
            if (this.slices.handleFrame(buffer, epoch)) return;  // a slice view's frame
            if (this.overlays.handleFrame(buffer)) return;       // an annotated screenshot copy
            // An ack belongs to the socket the frame came on.
            this.viewer.handleFrame(
                buffer, (id, heldMs) => c.epoch === epoch && c.send(messages.frameAck(id, 0, heldMs)),
                epoch);
        });
    }

    onServerError(m) {
        const text = describeError(m);
        this.notices.error(`Server: ${text}`, {code: m.code, field: m.field});
        if (m.field) this.quality.markRefused(m.field);
        if (this.opening && !this.viewer.hasPicture) {
            this.viewer.setStatus(
                `Could not open ${this.opening}: ${m.message || m.code}`, 'error');
            this.opening = '';
        }
        if (m.code === 'unauthorized') {
            sessionStorage.removeItem('obscura-token');
            this.settings.token = '';
            if (!this.viewer.hasPicture)
                this.viewer.setStatus(
                    `Access refused: ${
                        m.message || 'unauthorized'}. Reload the page to enter another token.`,
                    'error');
        }
    }

    wireViewer() {
        const v = this.viewer;
        v.onNeedKeyframe = () =>
            this.connection.isReady && this.connection.send(messages.requestKeyframe());
        v.addEventListener('frameheader', (e) => {
            const {header, payload, receivedAt} = e.detail;
            this.stats.frameReceived(receivedAt, payload.byteLength);
            this.screenshot.consume(header, payload);
            this.progress.frame(header, (header.flags & 4) !== 0, (header.flags & 2) !== 0);
        });
        v.addEventListener('frameshown', (e) => {
            const {header, shownAt, decodeMs} = e.detail;
            const sentAt = this.connection.takeSendTime(header.inputSeq);
            this.stats.frameShown(header, sentAt === undefined ? NaN : shownAt - sentAt, decodeMs);
        });
        v.addEventListener('framedropped', () => this.stats.frameDropped());
        v.addEventListener('frameerror', (e) => {
            this.notices.error(e.detail.message);
            if (!v.hasPicture) v.setStatus(e.detail.message, 'error');
        });
    }

    // ---- page
    wirePage() {
        $('shot').addEventListener('click', () => this.screenshot.take());
        $('share').addEventListener('click', () => this.share());
        $('reset').addEventListener('click', () => this.controls.reset());
        $('toggle-stats').addEventListener('click', () => this.stats.toggle());
        $('reconnect')
            .addEventListener(
                'click',
                () =>
                    (this.connection.state === 'waiting' ? this.connection.retryNow() :
                                                           this.connection.connect()));
        $('help-open').addEventListener('click', () => $('help').showModal());
        $('help-close').addEventListener('click', () => $('help').close());
        $('shot').disabled = true;
        document.addEventListener('keydown', (e) => {
            const t = e.target;
            if (t !== document.body && t !== document.documentElement)
                return;  // typing in a control
            this.controls.key(e);
        });
        if (!this.settings.size) new ResizeObserver(() => this.sizeViewport()).observe($('stage'));
    }

    shortcut(key) {
        if (key === 's' || key === 'S')
            this.screenshot.take();
        else if (key === 't' || key === 'T')
            this.stats.toggle();
        else if (key === ' ')
            this.dataset && this.connection.send(messages.requestStill());
        else if (key === '?' || key === 'h' || key === 'H')
            $('help').showModal();
        else
            return false;
        return true;
    }

    sizeViewport() {
        const canvas = $('view');
        const max = this.limits.max_viewport || 8192;
        let width;
        let height;
        if (this.settings.size) {
            ({width, height} = this.settings.size);
            canvas.style.width = `${width}px`;
            canvas.style.height = `${height}px`;
        } else {
            const stage = $('stage');
            const dpr = Math.min(window.devicePixelRatio || 1, 2);
            width = Math.round(stage.clientWidth * dpr);
            height = Math.round(stage.clientHeight * dpr);
        }
        width = Math.max(1, Math.min(max, width));
        height = Math.max(1, Math.min(max, height));
        const maxPixels = this.limits.max_pixels || DEFAULT_LIMITS.max_pixels;
        if (width * height > maxPixels) {
            const s = Math.sqrt(maxPixels / (width * height));
            width = Math.floor(width * s);
            height = Math.floor(height * s);
        }
        if (width === this.viewport.width && height === this.viewport.height) return;
        this.viewport = {width, height};
        this.viewer.setViewportSize(width, height);
        this.markDirty('viewport');
    }

    pick(x, y) {
        if (!this.dataset || this.watching || !this.connection.isReady) return;
        this.connection.send(messages.pick(x, y));
    }

    // A link that lets someone else watch this session: the server makes a
    // share token (create_share); the link carries it to join_session.
    share() {
        if (!this.connection.isReady) return this.notices.error('not connected: nothing to share');
        if (this.watching) return this.notices.error('a viewer cannot share the session');
        this.connection.send(messages.createShare());
    }

    // Test hook: whether the canvas shows a final frame of the newest input.
    settled() { return this.viewer.isSettled(this.connection.lastRenderSeq); }
}

const app = new App();
// Exposed for the browser tests and for debugging from the console.
window.obscura = app;
