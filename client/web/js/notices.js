// User-visible messages: errors from the server (code, text, field), client
// failures (decode, connection) and short notes. Each notice stays until
// dismissed or, for notes, a few seconds; identical ones are merged with a
// count so a stream of refusals does not flood the page.

import {el} from './dom.js';

const NOTE_MS = 4000;

export class Notices {
    constructor(container) {
        this.container = container;
        this.byKey = new Map();
        this.count = 0;
    }

    error(text, detail = {}) { return this.show('error', text, detail); }

    note(text) { return this.show('note', text, {}); }

    show(kind, text, detail) {
        ++this.count;
        const key = `${kind}:${text}`;
        const existing = this.byKey.get(key);
        if (existing) {
            existing.times += 1;
            existing.badge.textContent = `×${existing.times}`;
            existing.badge.hidden = false;
            this.container.append(existing.element);  // newest last
            return existing.element;
        }
        const badge = el('span', {class: 'badge', hidden: true});
        const close =
            el('button', {type: 'button', class: 'close', 'aria-label': 'Dismiss', text: '×'});
        const element =
            el('div', {
                class: `notice ${kind}`,
                role: kind === 'error' ? 'alert' : 'status',
                'data-code': detail.code || '',
                'data-field': detail.field || ''
            },
               el('span', {class: 'text', text}), badge, close);
        const entry = {element, badge, times: 1};
        const remove = () => {
            element.remove();
            this.byKey.delete(key);
        };
        close.addEventListener('click', remove);
        if (kind === 'note') setTimeout(remove, NOTE_MS);
        this.byKey.set(key, entry);
        this.container.append(element);
        while (this.container.children.length > 6) {
            const first = this.container.firstElementChild;
            for (const [k, v] of this.byKey)
                if (v.element === first) this.byKey.delete(k);
            first.remove();
        }
        return element;
    }

    clearErrors() {
        for (const [key, entry] of this.byKey) {
            if (key.startsWith('error:')) {
                entry.element.remove();
                this.byKey.delete(key);
            }
        }
    }
}
