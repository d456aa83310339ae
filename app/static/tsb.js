// Live progress: rows marked data-job-id/data-state that are not final are polled once a second.
(function () {
  "use strict";
  var FINAL = ["succeeded", "failed", "cancelled"];
  var PREFIX = "/ui";

  function pending() {
    return Array.prototype.filter.call(document.querySelectorAll(".progress[data-job-id]"), function (el) {
      return FINAL.indexOf(el.dataset.state) < 0;
    });
  }

  function update(el, job) {
    el.dataset.state = job.state;
    var state = el.querySelector(".state");
    state.textContent = job.state;
    state.className = "state state-" + job.state;
    el.querySelector("progress").value = job.percent;
    el.querySelector(".percent").textContent = job.percent.toFixed(1) + " %";
    el.querySelector(".counts").textContent = job.done + "/" + job.total + (job.failed ? ", " + job.failed + " failed" : "");
    if (el.dataset.reload && FINAL.indexOf(job.state) >= 0) {
      window.setTimeout(function () { window.location.reload(); }, 300);
    }
  }

  function poll() {
    var els = pending();
    if (!els.length) { return; }
    var ids = els.map(function (el) { return el.dataset.jobId; }).join(",");
    fetch(PREFIX + "/jobs/progress.json?ids=" + encodeURIComponent(ids), {credentials: "same-origin",
                                                                         headers: {"Accept": "application/json"}})
      .then(function (r) { return r.ok ? r.json() : null; })
      .then(function (data) {
        if (data) {
          els.forEach(function (el) { var j = data.jobs[el.dataset.jobId]; if (j) { update(el, j); } });
        }
      })
      .catch(function () {})
      .then(function () { window.setTimeout(poll, 1000); });
  }

  document.addEventListener("DOMContentLoaded", function () { window.setTimeout(poll, 1000); });
})();
