(function () {
  var out = document.getElementById("report-state");
  var frames = Array.prototype.slice.call(document.querySelectorAll("iframe.arena-replay"));
  function update() {
    var rendered = 0, drawn = 0;
    frames.forEach(function (f) {
      try {
        var s = f.contentDocument && f.contentDocument.getElementById("viewer-state");
        if (s && s.dataset.step !== undefined) {
          rendered += 1;
          drawn += Number(s.dataset.drawn || 0);
        }
      } catch (e) { /* a browser that isolates srcdoc frames: nothing to count */ }
    });
    out.dataset.viewers = String(frames.length);
    out.dataset.rendered = String(rendered);
    out.dataset.drawn = String(drawn);
  }
  frames.forEach(function (f) { f.addEventListener("load", update); });
  window.addEventListener("load", update);
  update();
})();
