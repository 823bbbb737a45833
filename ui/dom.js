/* dom.js -- the small helpers every part of the dashboard uses: element lookup, text, buttons,
 * numbers as the page writes them, and messages next to the control that caused them.
 *
 * A problem+json answer (FoamApi.ApiError) names the offending field in its detail ('cells'
 * must be ...); showError puts the message in that field's slot (an .err with data-for=NAME
 * inside the form it came from) and marks the control invalid, or else in the form's general
 * slot, so the user reads it where they typed. */
'use strict';

const FoamDom = (() => {
  const $ = id => document.getElementById(id);

  function say(id, text) { $(id).textContent = text; }

  function clearErrors(scope) {
    for (const e of scope.querySelectorAll('.err')) { e.textContent = ''; e.hidden = true; }
    for (const e of scope.querySelectorAll('[aria-invalid]')) e.removeAttribute('aria-invalid');
  }

  /* Show err next to the control named by err.field in scope, or in fallbackId's slot. */
  function showError(scope, err, fallbackId) {
    let slot = null, control = null;
    if (err.field) {
      control = scope.querySelector(`[name="${err.field}"]`);
      slot = scope.querySelector(`.err[data-for="${err.field}"]`);
    }
    if (!slot) slot = $(fallbackId);
    slot.textContent = err.status ? `${err.detail} (${err.status}${err.title ? ' ' + err.title : ''})` : err.detail;
    slot.hidden = false;
    if (control) { control.setAttribute('aria-invalid', 'true'); control.focus(); }
  }

  /* Editing a control in form clears that control's message. */
  function clearOnInput(form) {
    form.addEventListener('input', ev => {
      const n = ev.target.name;
      ev.target.removeAttribute('aria-invalid');
      for (const e of form.querySelectorAll(`.err[data-for="${n}"]`)) { e.textContent = ''; e.hidden = true; }
    });
  }

  function button(text, fn, label) {
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = text;
    if (label) b.setAttribute('aria-label', label);
    b.addEventListener('click', fn);
    return b;
  }

  function fmtNum(v) {
    if (typeof v !== 'number') return '';
    return Number.isInteger(v) ? String(v) : String(+v.toPrecision(5));
  }


  return { $, say, clearErrors, showError, clearOnInput, button, fmtNum };
})();
