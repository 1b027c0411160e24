// Quality and encoding settings (set_quality): interactive resolution
// scale, still sampling rate, the passes the idle still is refined over,
// frame encoding (from capabilities.encodings)
// and JPEG quality. Inputs carry the protocol's ranges as min/max so the
// browser marks bad values, but values are sent as typed: the server is the
// judge, and its refusal is shown (and the field highlighted).

import {el, field, section, slider} from './dom.js';

export class QualityPanel {
    constructor(container, {onChange, initial = {}}) {
        this.onChange = onChange;
        this.state = {
            interactive_scale: 0.5,
            still_quality: 1,
            still_passes: 4,
            encoding: 'jpeg',
            jpeg_quality: 85,
            ...initial
        };
        const s = this.state;
        // The encoding asked for (URL or select): kept while an encoding list
        // without it is shown (before welcome), chosen once it is offered.
        this.wantedEncoding = s.encoding;
        this.scale = slider({
            label: 'Interactive scale',
            min: 0.05,
            max: 1,
            step: 0.05,
            value: s.interactive_scale,
            name: 'interactive_scale',
            onInput: (v) => this.set({interactive_scale: v})
        });
        this.still = slider({
            label: 'Still quality',
            min: 0.25,
            max: 8,
            step: 0.25,
            value: s.still_quality,
            name: 'still_quality',
            onInput: (v) => this.set({still_quality: v})
        });
        this.passes = slider({
            label: 'Still passes',
            min: 1,
            max: 16,
            step: 1,
            value: s.still_passes,
            name: 'still_passes',
            onInput: (v) => this.set({still_passes: v})
        });
        this.encoding =
            el('select',
               {name: 'encoding', onchange: () => this.set({encoding: this.encoding.value})});
        this.jpeg = el('input', {
            type: 'number',
            class: 'num',
            name: 'jpeg_quality',
            min: 1,
            max: 100,
            step: 1,
            value: s.jpeg_quality,
            onchange: () => this.set({jpeg_quality: Number(this.jpeg.value)})
        });
        this.controls = {
            interactive_scale: this.scale.number,
            still_quality: this.still.number,
            still_passes: this.passes.number,
            encoding: this.encoding,
            jpeg_quality: this.jpeg
        };
        container.append(section(
            'Quality', this.scale.element, this.still.element, this.passes.element,
            el('div', {class: 'row'}, field('Encoding', this.encoding),
               field('JPEG quality', this.jpeg))));
        this.setEncodings(['jpeg', 'png', 'raw']);
    }

    setEncodings(list) {
        const encodings = Array.isArray(list) && list.length ? list : ['jpeg'];
        this.encoding.replaceChildren(
            ...encodings.map((e) => el('option', {value: e, text: e.toUpperCase()})));
        if (encodings.includes(this.wantedEncoding)) this.state.encoding = this.wantedEncoding;
        else if (!encodings.includes(this.state.encoding)) this.state.encoding = encodings[0];
        this.encoding.value = this.state.encoding;
    }

    set(partial) {
        Object.assign(this.state, partial);
        if (partial.encoding) this.wantedEncoding = partial.encoding;
        for (const c of Object.values(this.controls)) {
            c.classList.remove('refused');
            c.removeAttribute('aria-invalid');
        }
        this.onChange();
    }

    // Marks the control the server refused (error field = member name).
    markRefused(fieldPath) {
        const control = this.controls[fieldPath];
        if (!control) return false;
        control.classList.add('refused');
        control.setAttribute('aria-invalid', 'true');
        return true;
    }

    toMessage() { return {...this.state}; }
}
