// The side panel: legend, info box, face-pair selector (batch scenes) and the item list with
// toggles. It only reports what the person does (callbacks); main.js owns the state.
import { KIND_COLOURS, KIND_LABELS } from './palette.js';
import { formatNumber } from './data.js';

export class Panel {
  constructor(doc, data, items, { onToggle, onToggleAll, onHover, onPick, onPair }) {
    this.doc = doc;
    this.items = items;
    this.rows = new Map();

    const present = new Set(items.map((it) => it.kind));
    doc.getElementById('legend').innerHTML = Object.keys(KIND_COLOURS)
      .filter((k) => present.has(k))
      .map((k) => `<span><i class="swatch" style="background:${KIND_COLOURS[k]}"></i>${KIND_LABELS[k]}</span>`)
      .join('') || '<span>nothing found</span>';

    const pairBox = doc.getElementById('pair-box');
    const select = doc.getElementById('pair');
    if (data.kind === 'scene') {
      select.add(new Option(`all ${data.pairs.length} pairs`, '-1'));
      data.pairs.forEach((p, i) => select.add(new Option(`${p.name} (${p.curves.length} curves${p.points.length ? `, ${p.points.length} points` : ''})`, String(i))));
      select.addEventListener('change', () => onPair(Number(select.value)));
    } else {
      pairBox.hidden = true;
    }

    const list = doc.getElementById('list');
    const fragment = doc.createDocumentFragment();
    for (const it of items) {
      const li = doc.createElement('li');
      li.dataset.id = it.id;
      const box = doc.createElement('input');
      box.type = 'checkbox';
      box.checked = true;
      box.addEventListener('change', () => onToggle(it.id, box.checked));
      box.addEventListener('click', (e) => e.stopPropagation());
      li.append(box, ` ${label(it)}`);
      li.querySelector('input').insertAdjacentHTML('afterend', `<i class="swatch" style="background:${KIND_COLOURS[it.kind]}"></i>`);
      li.addEventListener('mouseenter', () => onHover(it.id));
      li.addEventListener('mouseleave', () => onHover(null));
      li.addEventListener('click', () => onPick(it.id));
      fragment.append(li);
      this.rows.set(it.id, { li, box });
    }
    list.append(fragment);
    const all = doc.getElementById('all');
    all.addEventListener('change', () => onToggleAll(all.checked));
    doc.getElementById('list-count').textContent = `${items.length} items`;
  }

  setVisible(visible) {
    for (const [id, { li, box }] of this.rows) {
      box.checked = visible.has(id);
      li.classList.toggle('off', !box.checked);
    }
  }

  setHighlight(id) {
    if (this.hot) this.hot.classList.remove('hot');
    this.hot = id ? this.rows.get(id)?.li : null;
    if (this.hot) this.hot.classList.add('hot');
  }

  setInfo(text) {
    this.doc.getElementById('info').textContent = text;
  }
}

function label(it) {
  switch (it.type) {
    case 'curve': return `curve ${it.index} · ${it.kind} · ${it.vertices} v · L ${formatNumber(it.length)}`;
    case 'point': return `point ${it.index}`;
    case 'overlap': return `overlap ${it.index}`;
    default: return `unresolved ${it.index}`;
  }
}
