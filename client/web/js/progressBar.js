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
        this.show(fraction, `${message.message || 'working'} ${Math.round(fraction * 100)}%`, true);
    }

    // Frames: progressive passes fill the bar; a final frame hides it.
    frame(header, isProgressive, isFinal) {
        if (this.taskId !== undefined) return;  // a task is showing
        if (isProgressive && header.passCount > 0 && header.pass + 1 < header.passCount) {
            this.show(
                (header.pass + 1) / header.passCount,
                `refining ${header.pass + 1}/${header.passCount}`, false);
        } else if (isFinal || isProgressive) {
            this.hide();
        }
    }

    local(fraction, text) { this.show(fraction, text, false); }

    show(fraction, text, cancellable) {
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
