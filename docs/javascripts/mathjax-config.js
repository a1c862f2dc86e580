// MathJax configuration for pymdownx.arithmatex (generic mode): typeset only the maths that
// arithmatex marked, with the bundled tex-svg.js (SVG output: no web fonts to load, so it
// also works when a page is opened as a file).
window.MathJax = {
  tex: {
    inlineMath: [["\\(", "\\)"]],
    displayMath: [["\\[", "\\]"]],
    processEscapes: true,
    processEnvironments: true,
  },
  options: {
    ignoreHtmlClass: ".*|",
    processHtmlClass: "arithmatex",
    enableMenu: false,
  },
};
