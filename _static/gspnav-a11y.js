/* The workbook's accessibility repairs of the book theme's markup (WCAG 2.1 AA; the axe audit of
   tools/check_accessibility.py checks every page).  jupyter-book adds every .js file of _static/.
   - The theme's buttons whose visible text is not part of their accessible name
     (label-content-name-mismatch): the search field's button is named by its visible text
     ("Search Ctrl+K") instead of a label without the shortcut; the icons of the colour-mode and
     search buttons are decoration, hidden from assistive technology (and the colour-mode icons lose
     the titles "Light", "Dark", "System Settings" that axe reads as the button's text, also once
     Font Awesome has made them <svg>); the toggles
     of folded cells are named by their visible text ("Show code cell source"), not a generic label.
   - The navigation's chevrons that fold a chapter's sections (summary-name) are named after the
     chapter.
   - The bibliography: docutils marks its list role="list" with entries role="doc-biblioentry"
     (deprecated in DPUB-ARIA 1.1, and not list items): they become list items.
   - The kernel-free sliders: values announced with their units, end-of-flight numbers in a polite
     live region after each move (announceSliders below).
   - Scrollable blocks (a wide table, a long code line, an output): each that scrolls is a
     focusable region named by what it holds, so the keyboard can scroll it
     (scrollable-region-focusable); re-checked when the page or the window changes size. */
(function () {
  'use strict';

  var ICONS = '.theme-switch-button i, .theme-switch-button svg, .search-button__button i, .search-button__button svg';

  function repairTheme() {
    document.querySelectorAll(ICONS).forEach(function (el) {
      if (el.getAttribute('aria-hidden') !== 'true') el.setAttribute('aria-hidden', 'true');
      if (el.hasAttribute('title')) el.removeAttribute('title');
      if (el.hasAttribute('aria-labelledby')) el.removeAttribute('aria-labelledby');
    });
    document.querySelectorAll('.theme-switch-button svg title').forEach(function (el) { el.remove(); });
    document.querySelectorAll('.search-button-field[aria-label]')
      .forEach(function (el) { el.removeAttribute('aria-label'); });
    document.querySelectorAll('summary[aria-label="Toggle hidden content"]')
      .forEach(function (el) { el.removeAttribute('aria-label'); });
    document.querySelectorAll('[role="list"] > [role="doc-biblioentry"]')
      .forEach(function (el) { el.setAttribute('role', 'listitem'); });
    // the navigation's chevron that folds a chapter's sections has no text (summary-name): it
    // is named after its chapter ("Sections of API reference")
    document.querySelectorAll('li.has-children > details > summary').forEach(function (el) {
      var link = el.parentElement.parentElement.querySelector(':scope > a');
      if (link && !el.textContent.trim() && !el.hasAttribute('aria-label')) {
        el.setAttribute('aria-label', 'Sections of ' + link.textContent.trim());
      }
    });
  }

  var SCROLLERS = '.pst-scrollable-table-container, .cell_output, .cell_output .output, ' +
    '.cell_output table, div.highlight pre, .gspnav-static pre, .table-wrapper, .gspnav-x-table, ' +
    'mjx-container[display="true"]';

  function kindOf(el) {
    if (el.matches('table') || el.querySelector('table')) return 'table';
    if (el.closest('.cell_input')) return 'code';
    if (el.matches('mjx-container')) return 'equation';
    return el.closest('.cell_output') ? 'output' : 'code';
  }

  function markScrollers() {
    document.querySelectorAll(SCROLLERS).forEach(function (el) {
      var style = getComputedStyle(el);
      var scrolls = /(auto|scroll)/.test(style.overflowX + style.overflowY) &&
        (el.scrollWidth > el.clientWidth + 1 || el.scrollHeight > el.clientHeight + 1);
      if (scrolls && !el.hasAttribute('tabindex')) {
        el.setAttribute('tabindex', '0');
        el.setAttribute('role', 'region');
        el.setAttribute('aria-label', 'scrollable ' + kindOf(el));
        el.dataset.gspnavScroller = '1';
      } else if (!scrolls && el.dataset.gspnavScroller) {
        ['tabindex', 'role', 'aria-label', 'data-gspnav-scroller'].forEach(function (a) { el.removeAttribute(a); });
      }
    });
  }

  /* The kernel-free sliders (gspnav.display.static_widgets): each slider announces its value with
     its unit ("correction time 295.5 s"), and a polite live region under the frame says, after
     each move, the end-of-flight numbers of the frame now shown (the first rows of its table). */
  function sliderText(input) {
    var row = input.closest('div');
    var value = row && row.querySelector('[class$="-value"]');
    return (input.getAttribute('aria-label') || '') + ' ' + (value ? value.textContent : input.value);
  }

  function endOfFlight(block) {
    var pre = block.querySelector('pre.gspnav-static-table');
    if (!pre) return '';
    var lines = pre.textContent.trim().split('\n');
    var head = lines[0].trim().split(/\s{2,}/).slice(1);
    // a column head "|δr| end, m" reads "|δr| 1162.863 m"
    var unit = head.map(function (h) { var m = /^(.*?) end, (.*)$/.exec(h); return m ? [m[1], ' ' + m[2]] : [h, '']; });
    return lines.slice(1).map(function (line) {
      var cells = line.trim().split(/\s{2,}/);
      return cells[0] + ' ' + cells.slice(1, 3).map(function (c, i) { return unit[i][0] + ' ' + c + unit[i][1]; })
        .join(', ');
    }).join('; ');
  }

  function announceSliders() {
    document.querySelectorAll('.gspnav-static').forEach(function (block) {
      if (block.dataset.gspnavAnnounced) return;
      block.dataset.gspnavAnnounced = '1';
      var live = document.createElement('p');
      live.className = 'gspnav-live visually-hidden';
      live.setAttribute('role', 'status');
      live.setAttribute('aria-live', 'polite');
      block.appendChild(live);
      var inputs = block.querySelectorAll('input[type="range"]');
      inputs.forEach(function (input) {
        input.setAttribute('aria-valuetext', sliderText(input));
        input.addEventListener('input', function () {
          inputs.forEach(function (i) { i.setAttribute('aria-valuetext', sliderText(i)); });
          live.textContent = 'End of flight with ' + Array.prototype.map.call(inputs, sliderText).join(', ') +
            '. ' + endOfFlight(block) + '.';
        });
      });
    });
  }

  function run() { repairTheme(); markScrollers(); announceSliders(); }

  /* Font Awesome's script turns the icons into <svg> with a <title> ("Light", "Dark") whenever it
     gets to them, before or after run(): the buttons are repaired again when their content changes
     (the repair itself changes nothing the second time, so the observer settles). */
  function watchIcons() {
    var observer = new MutationObserver(repairTheme);
    document.querySelectorAll('.theme-switch-button, .search-button__button').forEach(function (b) {
      observer.observe(b, { childList: true, subtree: true, attributes: true, attributeFilter: ['title'] });
    });
  }

  function start() { run(); watchIcons(); }
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
  else start();
  window.addEventListener('load', function () {
    run();
    if (window.MathJax && MathJax.startup && MathJax.startup.promise) MathJax.startup.promise.then(markScrollers);
  });
  var timer = null;
  window.addEventListener('resize', function () { clearTimeout(timer); timer = setTimeout(markScrollers, 200); });
})();
