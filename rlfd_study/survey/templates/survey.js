/* rlfd-study survey gating: per session the coach's clip first (when configured), the robot video when it
   has ended, the questions when the robot video has ended; submit only when complete.
   Plain ES5 and no external code, so it runs on the requester site and in an HTMLQuestion alike.
   (No template literals: MTurk substitutes every dollar-brace variable in the layout.) */
(function () {
  'use strict';
  var root = document.getElementById('rlfd-survey');
  var cfg = JSON.parse(document.getElementById('rlfd-survey-config').textContent);
  var SLACK_S = 3.0;    /* a playback step larger than this is a jump, not watching */
  var SEEK_TOL_S = 0.25;
  var params = parseQuery(window.location.search);
  var form = root.closest ? root.closest('form') : null;
  if (!form) { form = document.getElementById('mturk_form'); }
  var ended = {};          /* robot video of session k watched to the end */
  var endedCoach = {};     /* instructor clip of session k watched to the end */
  var unlocked = {1: true};
  var attempted = false;
  var blockReason = null;
  var smallScreen = false;
  var MAX_VIDEO_VH = 0.7;  /* survey.css: video { max-height: 70vh } */
  var ourDisabled = [];

  function parseQuery(search) {
    var out = {};
    search.replace(/^\?/, '').split('&').forEach(function (pair) {
      if (!pair) { return; }
      var i = pair.indexOf('=');
      var k = i < 0 ? pair : pair.slice(0, i);
      var v = i < 0 ? '' : pair.slice(i + 1);
      try { out[decodeURIComponent(k.replace(/\+/g, ' '))] = decodeURIComponent(v.replace(/\+/g, ' ')); }
      catch (e) { /* a malformed parameter is ignored */ }
    });
    return out;
  }

  function byId(id) { return document.getElementById(id); }
  function chars(text) { return Array.from ? Array.from(text.trim()).length : text.trim().length; }
  function short(text) { return text.length > 70 ? text.slice(0, 67).trim() + '\u2026' : text; }

  /* ---- where answers go: the requester site's form, or our own HTMLQuestion form ---- */
  function setUpSubmission() {
    var aid = params.assignmentId;
    if (aid === 'ASSIGNMENT_ID_NOT_AVAILABLE') {
      blockReason = 'This is a preview. Accept the HIT to answer the questions and submit.';
    }
    if (cfg.mode === 'question' && !blockReason) {
      var to = params.turkSubmitTo;
      var ok = false;
      if (aid && to) {
        try {
          var u = new URL(to);
          ok = (u.protocol === 'https:' || u.protocol === 'http:');
        } catch (e) { ok = false; }
      }
      if (ok) {
        form.action = to.replace(/\/+$/, '') + '/mturk/externalSubmit';
        byId('assignmentId').value = aid;
      } else {
        blockReason = 'This page was opened without a valid assignment (assignmentId and turkSubmitTo are missing), so it cannot be submitted.';
      }
    }
    if (!form) { blockReason = 'This survey is not inside a form, so it cannot be submitted.'; }
    var note = byId('rlfd-preview-note');
    if (blockReason) { note.textContent = blockReason; note.hidden = false; }
  }

  /* ---- videos: no seeking ahead before the first full viewing ---- */
  function setUpVideo(k) {
    watchToEnd(byId('rlfd-video-' + k), byId('rlfd-video-status-' + k), ended, k, function () {
      var q = byId('rlfd-questions-' + k);
      q.hidden = false;
      q.disabled = false;
    }, function () { return !cfg.instructorFirst || endedCoach[k]; },
    'Thank you for watching. Please answer the questions below (you may watch the video again).');
    if (cfg.instructorFirst) {
      watchToEnd(byId('rlfd-instructor-' + k), byId('rlfd-instructor-status-' + k), endedCoach, k, function () {
        byId('rlfd-robot-step-' + k).hidden = false;
      }, function () { return !!unlocked[k]; },
      'Thank you. Now watch the robot learning from the coach below (you may watch the coach again).');
    }
  }

  /* ---- one video: `done` runs once when it was watched to the end without jumping ahead ---- */
  function watchToEnd(v, status, endedMap, k, done, allowed, thanks) {
    var furthest = 0;
    v.addEventListener('play', function () {
      if (!endedMap[k] && !allowed()) { v.pause(); v.currentTime = 0; }  /* not its turn yet */
    });
    v.addEventListener('timeupdate', function () {
      if (!endedMap[k] && !allowed()) { return; }
      if (!endedMap[k] && !v.seeking && v.currentTime > furthest && v.currentTime - furthest < SLACK_S) {
        furthest = v.currentTime;
      }
    });
    v.addEventListener('seeking', function () {
      if (!endedMap[k] && v.currentTime > furthest + SEEK_TOL_S) {
        v.currentTime = furthest;
        status.textContent = 'Please watch the whole video; skipping ahead is possible only after it has ended once.';
      }
    });
    v.addEventListener('ratechange', function () {
      if (!endedMap[k] && v.playbackRate > 1) { v.playbackRate = 1; }
    });
    v.addEventListener('ended', function () {
      if (endedMap[k] || !allowed()) { return; }
      if (!(v.duration - furthest <= SLACK_S)) { v.currentTime = furthest; return; }
      endedMap[k] = true;
      status.textContent = thanks;
      status.className = 'rlfd-video-status rlfd-done';
      done();
      update();
    });
    v.addEventListener('error', function () {
      status.textContent = 'The video could not be loaded. Please reload the page; if it still fails, return the HIT and tell the requester.';
      status.className = 'rlfd-video-status rlfd-alert';
    });
  }

  /* ---- the device check: the gaze cue needs a video at least cfg.minVideoWidth px wide ---- */
  function px(style, name) { return parseFloat(style[name]) || 0; }
  function videoWidth() {
    var rs = window.getComputedStyle(root);
    var card = window.getComputedStyle(byId('rlfd-session-1'));
    var inner = root.clientWidth - px(rs, 'paddingLeft') - px(rs, 'paddingRight') -
      px(card, 'paddingLeft') - px(card, 'paddingRight') - px(card, 'borderLeftWidth') - px(card, 'borderRightWidth');
    return Math.floor(Math.min(inner, MAX_VIDEO_VH * window.innerHeight * 16 / 9));
  }
  function checkDevice() {
    if (!cfg.minVideoWidth) { return; }
    var width = videoWidth();
    smallScreen = width < cfg.minVideoWidth;
    byId('rlfd-device-min').textContent = String(cfg.minVideoWidth);
    byId('rlfd-device-width').textContent = String(Math.max(width, 0));
    byId('rlfd-device').hidden = !smallScreen;
    root.className = root.className.replace(/\s*rlfd-small-screen/g, '') + (smallScreen ? ' rlfd-small-screen' : '');
  }

  /* ---- what is still missing, in words a participant can act on ---- */
  function fieldValue(name) {
    var els = form ? form.elements[name] : null;
    if (!els) { els = root.querySelectorAll('[name="' + name + '"]'); }
    if (els.length === undefined || els.tagName) { els = [els]; }
    for (var i = 0; i < els.length; i++) {
      var el = els[i];
      if ((el.type === 'radio' || el.type === 'checkbox')) { if (el.checked) { return el.value; } }
      else { return el.value; }
    }
    return '';
  }

  function itemProblem(k, item) {
    var value = fieldValue('s' + k + '_' + item.id);
    if (item.kind === 'text') {
      var n = chars(value);
      if (n < item.minChars) {
        return 'write at least ' + item.minChars + ' characters (' + n + ' so far)';
      }
      return null;
    }
    return value ? null : 'choose an answer from 1 to 7';
  }

  function sessionMissing(k) {
    var out = [];
    if (!unlocked[k]) {
      out.push({field: null, text: 'not started yet (finish session ' + (k - 1) + ' first)'});
      return out;
    }
    if (cfg.instructorFirst && !endedCoach[k]) {
      out.push({field: null, text: "watch the coach's video to the end, then the robot's video"});
      return out;
    }
    if (!ended[k]) {
      out.push({field: null, text: cfg.instructorFirst ? "watch the robot's video to the end" : 'watch the video to the end'});
      return out;
    }
    cfg.items.forEach(function (item, i) {
      var p = itemProblem(k, item);
      if (p) { out.push({field: 's' + k + '_' + item.id, text: 'question ' + (i + 1) + ' (\u201c' + short(item.text) + '\u201d): ' + p}); }
    });
    return out;
  }

  function missing() {
    var out = [];
    if (smallScreen) {
      out.push({field: null, where: 'This screen', text: 'the videos need a larger screen: please use a computer'});
      return out;
    }
    if (cfg.demographics) {
      var age = fieldValue('age').trim();
      var n = /^[0-9]+$/.test(age) ? parseInt(age, 10) : NaN;
      if (!(n >= cfg.minAge && n <= cfg.maxAge)) {
        out.push({field: 'age', where: 'About you', text: 'your age (a whole number from ' + cfg.minAge + ' to ' + cfg.maxAge + ')'});
      }
      if (!fieldValue('gender')) { out.push({field: 'gender', where: 'About you', text: 'your gender'}); }
    }
    (cfg.screening || []).forEach(function (s) {
      if (!fieldValue(s.field)) { out.push({field: s.field, where: 'About you', text: 'yes or no: \u201c' + short(s.text) + '\u201d'}); }
    });
    for (var k = 1; k <= cfg.sessions; k++) {
      sessionMissing(k).forEach(function (m) { m.where = 'Session ' + k; out.push(m); });
    }
    return out;
  }

  function submitButtons() {
    var list = [];
    var b = byId('submitButton');
    if (b) { list.push(b); }
    if (form) {
      var more = form.querySelectorAll('[type=submit]');
      for (var i = 0; i < more.length; i++) { if (list.indexOf(more[i]) < 0) { list.push(more[i]); } }
    }
    return list;
  }

  function updateCounts() {
    var counts = root.querySelectorAll('.rlfd-count');
    for (var i = 0; i < counts.length; i++) {
      var c = counts[i];
      var n = chars(fieldValue(c.getAttribute('data-for')));
      var min = parseInt(c.getAttribute('data-min'), 10);
      c.textContent = n + (n === 1 ? ' character' : ' characters') + ' (at least ' + min + ' needed)';
      c.className = n >= min ? 'rlfd-count rlfd-ok' : 'rlfd-count';
    }
  }

  function update() {
    checkDevice();
    updateCounts();
    for (var k = 2; k <= cfg.sessions; k++) {
      if (!unlocked[k] && ended[k - 1] && sessionMissing(k - 1).length === 0) {
        unlocked[k] = true;
        byId('rlfd-locked-' + k).hidden = true;
        byId(cfg.instructorFirst ? 'rlfd-instructor-step-' + k : 'rlfd-robot-step-' + k).hidden = false;
      }
    }
    var m = missing();
    var box = byId('rlfd-status');
    var list = byId('rlfd-missing-list');
    while (list.firstChild) { list.removeChild(list.firstChild); }
    m.forEach(function (x) {
      var li = document.createElement('li');
      li.textContent = x.where + ': ' + x.text;
      list.appendChild(li);
    });
    byId('rlfd-missing').hidden = m.length === 0;
    byId('rlfd-ready').hidden = m.length > 0 || !!blockReason;
    box.className = 'rlfd-card rlfd-status' + (attempted && (m.length || blockReason) ? ' rlfd-alert' : '');
    var bad = {};
    m.forEach(function (x) { if (x.field) { bad[x.field] = true; } });
    var qs = root.querySelectorAll('.rlfd-q');
    for (var i = 0; i < qs.length; i++) {
      var f = qs[i].getAttribute('data-field');
      qs[i].className = qs[i].className.replace(/\s*rlfd-missing/g, '') + (attempted && bad[f] ? ' rlfd-missing' : '');
    }
    var block = m.length > 0 || !!blockReason;
    submitButtons().forEach(function (b) {
      if (block && !b.disabled) { b.disabled = true; ourDisabled.push(b); }
      if (!block && ourDisabled.indexOf(b) >= 0) { b.disabled = false; }
    });
    return m;
  }

  function guard(e) {
    if (!form || e.target !== form) { return; }
    var m = update();
    if (m.length || blockReason) {
      e.preventDefault();
      e.stopImmediatePropagation();
      attempted = true;
      update();
      byId('rlfd-block-reason').textContent = blockReason || 'Your answers were not submitted yet. Please complete:';
      byId('rlfd-status').scrollIntoView({block: 'center'});
    }
  }

  setUpSubmission();
  for (var k = 1; k <= cfg.sessions; k++) { setUpVideo(k); }
  root.addEventListener('input', update);
  root.addEventListener('change', update);
  window.addEventListener('submit', guard, true);
  if (document.readyState === 'loading') { document.addEventListener('DOMContentLoaded', update); }
  update();
  window.addEventListener('load', update);
  window.addEventListener('resize', update);
}());
