/* Prolific on Turkle: the three Prolific values into their hidden fields (the lab's middleware puts
   them on the task frame's query string), and after a successful submission the top window goes to
   Prolific's completion URL. Turkle answers a submission with a redirect (to its index, or with
   auto-accept to the next task): it is not followed, so no second row is taken.
   Plain ES5; no dollar-brace (Turkle fills those from the batch row). */
(function () {
  'use strict';
  var cfg = JSON.parse(document.getElementById('rlfd-prolific-config').textContent);
  var NAMES = {PROLIFIC_PID: 'rlfd-prolific-pid', STUDY_ID: 'rlfd-prolific-study', SESSION_ID: 'rlfd-prolific-session'};
  var params = {};
  window.location.search.replace(/^\?/, '').split('&').forEach(function (pair) {
    var i = pair.indexOf('=');
    if (i > 0) {
      try { params[decodeURIComponent(pair.slice(0, i))] = decodeURIComponent(pair.slice(i + 1).replace(/\+/g, ' ')); }
      catch (e) { /* a malformed parameter is ignored */ }
    }
  });
  Object.keys(NAMES).forEach(function (name) {
    document.getElementById(NAMES[name]).value = params[name] || '';
  });
  var note = document.getElementById('rlfd-prolific-note');
  var form = document.getElementById('rlfd-prolific-pid').form;
  var sending = false;
  function say(text) {
    note.textContent = text;
    note.hidden = false;
    note.scrollIntoView({block: 'center'});
  }
  if (!params.PROLIFIC_PID) {
    say('This page was opened without your Prolific ID. Please open the study from Prolific, so that your answers can be credited to you.');
  }
  window.addEventListener('submit', function (e) {
    if (e.target !== form || e.defaultPrevented) { return; }
    e.preventDefault();
    if (!params.PROLIFIC_PID) {
      say('Your answers were not submitted: this page was opened without your Prolific ID. Please open the study from Prolific.');
      return;
    }
    if (sending) { return; }
    sending = true;
    var buttons = form.querySelectorAll('[type=submit]');
    for (var i = 0; i < buttons.length; i++) { buttons[i].disabled = true; }
    fetch(form.action, {method: 'POST', body: new FormData(form), credentials: 'same-origin', redirect: 'manual'})
      .then(function (r) {
        if (r.type === 'opaqueredirect' || r.ok) {
          window.top.location.href = cfg.completionUrl;
          return;
        }
        throw new Error('HTTP ' + r.status);
      })
      .catch(function (err) {
        sending = false;
        for (var j = 0; j < buttons.length; j++) { buttons[j].disabled = false; }
        say('Your answers could not be sent (' + err.message + '). Please check your connection and press Submit again.');
      });
  });
}());
