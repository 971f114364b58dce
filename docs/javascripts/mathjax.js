// MathJax 3 for the site. It typesets only the math of the Markdown pages
// (pymdownx.arithmatex, generic mode: \(...\) and \[...\] in elements of class "arithmatex")
// and of the notebooks' Markdown cells (raw $...$ and $$...$$ in elements of class
// "jp-RenderedMarkdown"); other text, and code anywhere, is left alone.
function typesetSite() {
  const elements = Array.from(document.querySelectorAll(".arithmatex, .jp-RenderedMarkdown"));
  return elements.length ? MathJax.typesetPromise(elements) : Promise.resolve();
}

window.MathJax = {
  tex: {
    inlineMath: [["\\(", "\\)"], ["$", "$"]],
    displayMath: [["\\[", "\\]"], ["$$", "$$"]],
    processEscapes: true,
    processEnvironments: true,
  },
  startup: {
    typeset: false,
    pageReady: () => MathJax.startup.defaultPageReady().then(typesetSite),
  },
};
