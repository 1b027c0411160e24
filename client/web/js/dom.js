// Small DOM helpers shared by the panels: element creation and labelled
// controls (every control gets a <label for>, for screen readers).

let nextId = 0;

export function el(tag, attrs = {}, ...children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs)) {
        if (v === undefined || v === null || v === false) continue;
        if (k === 'class')
            e.className = v;
        else if (k === 'text')
            e.textContent = v;
        else if (k.startsWith('on') && typeof v === 'function')
            e.addEventListener(k.slice(2), v);
        else if (k in e && typeof v !== 'string')
            e[k] = v;
        else
            e.setAttribute(k, v === true ? '' : String(v));
    }
    for (const c of children.flat())
        if (c !== null && c !== undefined) e.append(c);
    return e;
}

export function uniqueId(prefix) { return `${prefix}-${++nextId}`; }

// <div class="field"><label for=id>text</label> control [extra]</div>
export function field(text, control, ...extra) {
    if (!control.id) control.id = uniqueId('ctl');
    return el('div', {class: 'field'}, el('label', { for: control.id, text
              }), control, ...extra);
}

// A range slider with a number box bound to it; onInput(value) on any edit.
export function slider({label, min, max, step, value, onInput, title, name}) {
    const range = el('input', {type: 'range', min, max, step, value, title, 'aria-label': label});
    // step="any" on the box: typed values are not snapped (the server judges them).
    const number =
        el('input', {type: 'number', min, max, step: 'any', value, title, name, class: 'num'});
    range.addEventListener('input', () => {
        number.value = range.value;
        onInput(Number(range.value));
    });
    number.addEventListener('change', () => {
        range.value = number.value;
        onInput(Number(number.value));
    });
    const set = (v) => {
        range.value = v;
        number.value = v;
    };
    return {element: field(label, number, range), range, number, set};
}

export function section(title, ...children) {
    const details =
        el('details', {class: 'section', open: true}, el('summary', {text: title}), ...children);
    return details;
}
