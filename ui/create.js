/* create.js -- the new-session form, built from GET /v1/models: a model, its presets, cells,
 * seed and every option the running daemon lists (type, bounds, default, meaning), so a new
 * option appears without a page change. The server checks what is sent; its problem detail
 * is shown next to the field it names. formBody() is also the model half of an ensemble. */
'use strict';

const FoamCreate = (() => {
  const { $, clearErrors, showError } = FoamDom;
  const { state, record } = FoamState;

  function field(name, label, input, doc) {
    const wrap = document.createElement('div');
    wrap.className = 'field';
    const l = document.createElement('label');
    l.textContent = label;
    input.name = name;
    input.id = 'f-' + name;
    l.htmlFor = input.id;
    const err = document.createElement('span');
    err.className = 'err';
    err.dataset.for = name;
    err.hidden = true;
    err.setAttribute('role', 'alert');
    wrap.append(l, input);
    if (doc) { const d = document.createElement('small'); d.textContent = doc; wrap.append(d); }
    wrap.append(err);
    return wrap;
  }

  function select(values, def) {
    const s = document.createElement('select');
    for (const v of values) {
      const o = document.createElement('option');
      o.value = o.textContent = v;
      if (v === def) o.selected = true;
      s.append(o);
    }
    return s;
  }

  function optionInput(o) {
    if (o.choices) return select(o.choices, o.default);
    const i = document.createElement('input');
    if (o.type === 'boolean') {
      i.type = 'checkbox';
      i.checked = o.default === 'true';
    } else if (o.type === 'integer' || o.type === 'number') {
      i.type = 'number';
      if (o.min !== undefined) i.min = o.min;
      if (o.max !== undefined) i.max = o.max;
      i.step = o.type === 'integer' ? '1' : 'any';
      i.placeholder = o.default !== undefined ? `default ${o.default}` : '';
    } else if (o.type === 'histogram') {
      i.type = 'text';
      i.placeholder = 'side:count, e.g. 5:100, 6:800, 7:100';
    } else {
      i.type = 'text';
      i.placeholder = o.default || '';
    }
    i.dataset.type = o.type;
    return i;
  }

  function build() {
    const form = $('create');
    const model = select(state.models.map(m => m.name), 'meanfield');
    const box = $('create-fields');
    box.replaceChildren(field('model', 'model', model));
    const rest = document.createElement('div');
    box.append(rest);
    const fill = () => {
      const m = state.models.find(x => x.name === model.value);
      const cells = document.createElement('input');
      cells.type = 'number'; cells.min = '1'; cells.step = '1'; cells.value = '10000';
      const seed = document.createElement('input');
      seed.type = 'number'; seed.min = '0'; seed.step = '1'; seed.placeholder = 'random';
      rest.replaceChildren(field('preset', 'preset', select(m.presets, m.presets[0])),
                           field('cells', 'cells', cells), field('seed', 'seed', seed),
                           ...m.options.map(o => field(o.name, o.name, optionInput(o), o.doc)));
      clearErrors(form);
    };
    model.addEventListener('change', fill);
    fill();
  }

  /* "5:100, 6:800" (or a JSON object) -> {"5":100,"6":800}; anything else is passed on as
   * text, so the server's own message explains what is wrong with it. */
  function parseHistogram(text) {
    text = text.trim();
    if (text.startsWith('{')) { try { return JSON.parse(text); } catch { return text; } }
    const out = {};
    for (const part of text.split(/[\s,;]+/).filter(Boolean)) {
      const m = /^(-?\d+)\s*[:=]\s*(-?[\d.eE+-]+)$/.exec(part);
      if (!m) return text;
      out[m[1]] = Number(m[2]);
    }
    return out;
  }

  function formBody(form) {
    const body = {};
    for (const i of form.querySelectorAll('[name]')) {
      if (i.type === 'checkbox') { if (i.checked) body[i.name] = true; continue; }
      if (i.value === '') continue;
      if (i.dataset.type === 'histogram') body[i.name] = parseHistogram(i.value);
      else if (i.type === 'number') body[i.name] = Number(i.value);
      else body[i.name] = i.value;
    }
    return body;
  }

  async function create(ev) {
    ev.preventDefault();
    const form = $('create');
    clearErrors(form);
    const btn = $('create-btn');
    btn.disabled = true;
    try {
      const body = formBody(form);
      if (state.caps.ensembles && $('r-every').value !== '') { /* blank: no series, the fallback */
        const num = id => $(id).value === '' ? undefined : Number($(id).value);
        body.record = { every: num('r-every'), from: 0, to: num('r-to'), K: num('r-K') };
      }
      const s = await FoamApi.request('POST', '/v1/sessions', body);
      record(s.id).series = !!body.record;
      await FoamSessions.refresh();
      FoamStep.open(s.id);
    } catch (e) {
      showError(form, e, 'create-err');
    } finally {
      btn.disabled = false;
    }
  }

  function init() { $('create').addEventListener('submit', create); }

  return { init, build, formBody };
})();
