// Method selector. Its parameter controls are generated from the parameter
// schemas in welcome.capabilities.methods ({name, type, min, max, default,
// choices, help}); a type this client does not know gets a JSON text box, so
// a newer server's parameters stay usable. Values are sent as they are: the
// server validates them and its refusals are shown to the user.

import {hexToLinear, linearToSrgb, srgbToHex} from './color.js';
import {el, field, section, slider} from './dom.js';

export class MethodPanel {
    constructor(container, {onChange}) {
        this.onChange = onChange;
        this.methods = [];
        this.values = {};  // method name -> {parameter -> value}
        this.select =
            el('select', {name: 'method', onchange: () => this.choose(this.select.value, true)});
        this.description = el('div', {class: 'hint'});
        this.params = el('div', {class: 'params'});
        container.append(
            section('Method', field('Method', this.select), this.description, this.params));
    }

    setMethods(methods) {
        this.methods = (Array.isArray(methods) ? methods : [])
                           .filter((m) => m && typeof m.name === 'string' && m.name);
        this.select.replaceChildren(...this.methods.map(
            (m) => el('option', {value: m.name, text: m.label || m.title || m.name})));
        if (this.methods.length === 0) {
            this.select.append(el('option', {value: '', text: 'no methods offered'}));
            return;
        }
        const keep = this.methods.find((m) => m.name === this.current);
        this.choose(keep ? keep.name : this.methods[0].name, false);
    }

    get method() { return this.methods.find((m) => m.name === this.current); }

    choose(name, notify) {
        this.current = name;
        this.select.value = name;
        const method = this.method;
        if (!method) return;
        this.description.textContent = method.description || method.help || '';
        const values = (this.values[name] ||= {});
        const schema = Array.isArray(method.parameters) ? method.parameters : [];
        this.params.replaceChildren(
            ...schema.filter((p) => p && p.name).map((p) => this.control(p, values)));
        if (schema.length === 0)
            this.params.append(el('div', {class: 'hint', text: 'This method has no parameters.'}));
        if (notify) this.onChange();
    }

    control(p, values) {
        const set = (v) => {
            values[p.name] = v;
            this.onChange();
        };
        const current = values[p.name] ?? p.default;
        const label = p.label || p.name;
        const title = p.help || undefined;
        const wrap = (element) => {
            element.dataset.param = p.name;
            return element;
        };
        switch (p.type) {
            case 'float':
            case 'int': {
                const min = Number.isFinite(p.min) ? p.min : undefined;
                const max = Number.isFinite(p.max) ? p.max : undefined;
                const step = p.type === 'int' ? 1 : stepFor(min, max);
                if (min !== undefined && max !== undefined) {
                    const s = slider({
                        label,
                        min,
                        max,
                        step,
                        value: current ?? min,
                        title,
                        name: `param-${p.name}`,
                        onInput: set
                    });
                    return wrap(s.element);
                }
                const input = el('input', {
                    type: 'number',
                    class: 'num',
                    step,
                    min,
                    max,
                    value: current ?? 0,
                    title,
                    name: `param-${p.name}`,
                    onchange: () => set(Number(input.value))
                });
                return wrap(field(label, input));
            }
            case 'bool': {
                const input = el('input', {
                    type: 'checkbox',
                    title,
                    name: `param-${p.name}`,
                    checked: !!current,
                    onchange: () => set(input.checked)
                });
                return wrap(field(label, input));
            }
            case 'color': {
                const linear = Array.isArray(current) ? current : [1, 1, 1];
                const input = el('input', {
                    type: 'color',
                    title,
                    name: `param-${p.name}`,
                    value: srgbToHex(linear.map(linearToSrgb)),
                    oninput: () => set(hexToLinear(input.value))
                });
                return wrap(field(label, input));
            }
            case 'enum': {
                const choices = Array.isArray(p.choices) ? p.choices : [];
                const input =
                    el('select', {title, name: `param-${p.name}`, onchange: () => set(input.value)},
                       ...choices.map((c) => el('option', {value: c, text: c})));
                if (current !== undefined) input.value = current;
                return wrap(field(label, input));
            }
            default: {
                const input = el('input', {
                    type: 'text',
                    title,
                    name: `param-${p.name}`,
                    value: current === undefined ? '' : JSON.stringify(current)
                });
                input.addEventListener('change', () => {
                    try {
                        set(JSON.parse(input.value));
                        input.setCustomValidity('');
                    } catch {
                        input.setCustomValidity('not JSON');
                        input.reportValidity();
                    }
                });
                return wrap(field(`${label} (${p.type || 'value'})`, input));
            }
        }
    }

    // set_method body: only the values the user changed; the server completes
    // the rest with the schema's defaults.
    toMessage() {
        if (!this.current) return null;
        return {name: this.current, parameters: {...(this.values[this.current] || {})}};
    }
}

function stepFor(min, max) {
    if (min === undefined || max === undefined) return 'any';
    const span = max - min;
    return span > 0 ? Number((span / 200).toPrecision(2)) : 'any';
}
