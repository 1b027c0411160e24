// Dataset picker (list_datasets / open_dataset) and upload form. Upload is
// offered only when the server lists the "upload" feature in welcome.

import {el, field, section} from './dom.js';

export class DatasetPanel {
    constructor(container, {onOpen, onRefresh, onUpload}) {
        this.onOpen = onOpen;
        this.datasets = [];
        this.select = el('select', {name: 'dataset'});
        this.openButton = el('button', {
            type: 'button',
            text: 'Open',
            onclick: () => this.select.value && onOpen(this.select.value)
        });
        const refresh = el('button', {
            type: 'button',
            class: 'small',
            text: 'Refresh',
            'aria-label': 'Refresh the dataset list',
            onclick: () => onRefresh()
        });
        this.info = el('div', {class: 'hint', 'aria-live': 'polite'});
        this.file = el('input', {
            type: 'file',
            name: 'upload-file',
            accept: '.nrrd,.nhdr,.nii,.nii.gz,.mhd,.mha,.raw,.vti,.dcm,.zip'
        });
        this.name =
            el('input', {type: 'text', name: 'upload-name', placeholder: 'name in the catalog'});
        this.uploadButton = el(
            'button', {type: 'button', text: 'Upload', onclick: () => this.startUpload(onUpload)});
        this.uploadHint = el('div', {class: 'hint'});
        this.file.addEventListener('change', () => {
            const f = this.file.files[0];
            if (f && !this.name.value) this.name.value = f.name.replace(/\.(nii\.gz|[^.]+)$/, '');
        });
        this.uploadBox =
            el('div', {class: 'upload'}, field('File', this.file), field('Name', this.name),
               this.uploadButton, this.uploadHint);
        container.append(section(
            'Dataset',
            el('div', {class: 'row'}, field('Dataset', this.select), this.openButton, refresh),
            this.info, this.uploadBox));
        this.setUploadSupported(false);
    }

    setDatasets(list) {
        this.datasets = Array.isArray(list) ? list : [];
        const previous = this.select.value;
        this.select.replaceChildren(...this.datasets.map(
            (d) => el('option', {
                value: d.id,
                text: `${d.name || d.id}${Array.isArray(d.dims) ? ` (${d.dims.join('×')})` : ''}`
            })));
        if (this.datasets.length === 0)
            this.select.append(el('option', {value: '', text: 'no datasets'}));
        if (this.datasets.some((d) => d.id === previous)) this.select.value = previous;
    }

    setOpened(dataset) {
        if (!dataset) {
            this.info.textContent = 'No dataset open.';
            return;
        }
        if (this.datasets.some((d) => d.id === dataset.id)) this.select.value = dataset.id;
        const parts = [
            Array.isArray(dataset.dims) ? dataset.dims.join('×') : '',
            dataset.type,
            dataset.modality,
            Array.isArray(dataset.spacing) ?
                `spacing ${dataset.spacing.map((s) => +Number(s).toFixed(3)).join('×')} mm` :
                '',
            Array.isArray(dataset.value_range) ? `range ${dataset.value_range.join(' … ')}` : '',
        ].filter(Boolean);
        this.info.textContent = `Open: ${dataset.name || dataset.id} — ${parts.join(', ')}`;
    }

    setUploadSupported(supported) {
        this.uploadSupported = supported;
        for (const c of [this.file, this.name, this.uploadButton]) c.disabled = !supported;
        this.uploadHint.textContent = supported ? '' : 'This server does not offer upload.';
    }

    async startUpload(onUpload) {
        const file = this.file.files[0];
        if (!file) return (this.uploadHint.textContent = 'Choose a file first.');
        const name = this.name.value.trim() || file.name;
        this.uploadButton.disabled = true;
        try {
            await onUpload(file, name);
            this.uploadHint.textContent = `Uploaded ${file.name}.`;
        } catch (e) {
            this.uploadHint.textContent = `Upload failed: ${e.message}`;
        } finally {
            this.uploadButton.disabled = !this.uploadSupported;
        }
    }
}
