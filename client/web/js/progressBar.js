// Progress of server tasks (progress messages: loading, preprocessing,
// verifying an upload) and of progressive frames (pass / pass_count). The
// newest task wins the bar; a task at fraction 1 hides it. Cancel sends
// cancel_task for the task shown.

import {el} from './dom.js';

export class ProgressBar {
    constructor(container, {onCancel}) {
        this.bar = el('progress', {max: 1, value: 0, 'aria-label': 'Task progress'});
        this.label = el('span', {class: 'progress-label'});
        this.cancel = el('button', {
            type: 'button',
            class: 'small',
            text: 'Cancel',
            onclick: () => this.taskId !== undefined && onCancel(this.taskId)
        });
        this.element =
            el('div', {class: 'progress', hidden: true, role: 'status'}, this.label, this.bar,
               this.cancel);
        container.append(this.element);
        this.taskId = undefined;
    }

    task(message) {
        const fraction = Math.max(0, Math.min(1, Number(message.fraction) || 0));
        if (fraction >= 1) {
            if (this.taskId === message.task_id) this.hide();
            return;
        }
        this.taskId = message.task_id;
        // Progressive refinement reports samples; it is not a cancellable task.
        const refinement = message.samples !== undefined;
        const detail = refinement && message.samples > 1 ? ` (${message.samples} samples)` : '';
        this.show(
            fraction, `${message.message || 'working'} ${Math.round(fraction * 100)}%${detail}`,
            !refinement);
    }

    // Frames: progressive passes fill the bar (indeterminate when the
    // server does not know the pass count); a final frame hides it.
    frame(header, isProgressive, isFinal) {
        if (this.taskId !== undefined) return;  // a task is showing
        if (isProgressive && !isFinal) {
            const known = header.passCount > 0;
            if (known && header.pass + 1 >= header.passCount) return this.hide();
            const text = known ? `refining ${header.pass + 1}/${header.passCount}` :
                                 `refining, pass ${header.pass + 1}`;
            this.show(known ? (header.pass + 1) / header.passCount : null, text, false);
        } else if (isFinal) {
            this.hide();
        }
    }

    local(fraction, text) { this.show(fraction, text, false); }

    show(fraction, text, cancellable) {
        if (fraction === null)
            this.bar.removeAttribute('value');  // indeterminate
        else
            this.bar.value = fraction;
        this.label.textContent = text;
        this.cancel.hidden = !cancellable;
        this.element.hidden = false;
    }

    hide() {
        this.taskId = undefined;
        this.element.hidden = true;
    }
}
