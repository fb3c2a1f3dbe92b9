// litmus report: filters, the expected/observed slider and flip, the magnifier with pixel values.
// The page is complete without this file; pixel values come from pixels/case-N.js (window.LITMUS_PIXELS),
// never from reading the PNGs back (Chromium taints canvases for file:// images).
"use strict";
document.documentElement.classList.add("js");

function applyFilters(form) {
  const failedOnly = form.querySelector("[name=failed-only]").checked;
  const feature = form.querySelector("[name=feature]").value;
  const text = form.querySelector("[name=search]").value.trim().toLowerCase();
  const bad = new Set(["fail", "crash", "timeout", "gl-error"]);
  let shown = 0, total = 0;
  document.querySelectorAll("[data-filter]").forEach((el) => {
    total += 1;
    const ok = (!failedOnly || bad.has(el.dataset.status)) &&
      (!feature || el.dataset.feature === feature) &&
      (!text || el.textContent.toLowerCase().includes(text));
    el.classList.toggle("hidden-by-filter", !ok);
    if (ok) shown += 1;
  });
  const count = form.querySelector(".filter-count");
  if (count) count.textContent = `${shown} of ${total} shown`;
}

function setupFilters() {
  // ?failed=1&feature=NAME&q=TEXT preset the filters, so a filtered view can be linked to
  const params = new URLSearchParams(window.location.search);
  document.querySelectorAll("form.filters").forEach((form) => {
    if (params.get("failed") === "1") form.querySelector("[name=failed-only]").checked = true;
    const feature = form.querySelector("[name=feature]");
    if (params.get("feature") && [...feature.options].some((o) => o.value === params.get("feature"))) {
      feature.value = params.get("feature");
    }
    if (params.get("q")) form.querySelector("[name=search]").value = params.get("q");
    form.addEventListener("input", () => applyFilters(form));
    form.addEventListener("submit", (e) => e.preventDefault());
    applyFilters(form);
  });
}

function markImages() {  // a missing or broken picture says so in words instead of an empty box
  document.querySelectorAll("img").forEach((img) => {
    const done = () => {
      const ok = img.naturalWidth > 0;
      img.dataset.loaded = ok ? "yes" : "no";
      if (!ok && !img.nextElementSibling?.classList.contains("img-missing")) {
        const note = document.createElement("span");
        note.className = "img-missing error";
        note.textContent = `image did not load: ${img.getAttribute("src")}`;
        img.after(note);
      }
    };
    if (img.complete) done(); else { img.addEventListener("load", done); img.addEventListener("error", done); }
  });
}

function setupCompare(box) {
  const top = box.querySelector("img.top");
  const slider = box.parentElement.querySelector("input.slider");
  const flip = box.parentElement.querySelector("button.flip");
  const label = box.parentElement.querySelector(".compare-label");
  const set = (v) => {
    top.style.clipPath = `inset(0 0 0 ${v}%)`;
    if (label) label.textContent = `left of the line: expected, right: observed (${Math.round(v)}%)`;
  };
  slider.addEventListener("input", () => set(Number(slider.value)));
  let flipped = false;
  flip.addEventListener("click", () => {
    flipped = !flipped;
    slider.value = flipped ? 0 : 100;
    set(Number(slider.value));
    if (label) label.textContent = flipped ? "showing: observed" : "showing: expected";
  });
  set(Number(slider.value));
}

function fmt(v) {
  return v === null || v === undefined ? "—" : v.map((x) => x.toFixed(4)).join(" ");
}

function heatColour(r) {  // the heatmap PNG's colour map (static/heat-lut.js), 0 .. 2 L
  const lut = window.LITMUS_HEAT || ["#000000", "#ffffff"];
  return lut[Math.round(Math.max(0, Math.min(1, r / 2)) * (lut.length - 1))];
}

function setupMagnifier(mag) {
  const id = mag.dataset.case;
  const data = (window.LITMUS_PIXELS || {})[id];
  const readout = mag.querySelector(".readout");
  if (!data) { readout.textContent = "pixel values not available"; return; }
  const canvas = mag.querySelector("canvas");
  const ctx = canvas.getContext("2d");
  const which = mag.querySelector("select");
  const span = 15, cell = Math.floor(canvas.width / span);
  let centre = data.worst ? data.worst.slice() : [Math.floor(data.w / 2), Math.floor(data.h / 2)];
  const draw = () => {
    const layer = which.value;
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    const half = Math.floor(span / 2);
    for (let j = 0; j < span; j++) {
      for (let i = 0; i < span; i++) {
        const x = centre[0] - half + i, row = centre[1] - half + j;
        if (x < 0 || row < 0 || x >= data.w || row >= data.h) { ctx.fillStyle = "#fff"; }
        else if (layer === "ratio") {
          const r = data.ratio[row][x];
          ctx.fillStyle = r === null ? "rgb(96,110,128)" : heatColour(r);
        } else {
          const p = data[layer][row][x];
          ctx.fillStyle = `rgb(${p.slice(0, 3).map((c) => Math.round(Math.max(0, Math.min(1, c)) * 255)).join(",")})`;
        }
        ctx.fillRect(i * cell, j * cell, cell, cell);
      }
    }
    ctx.strokeStyle = "#0af"; ctx.lineWidth = 2;
    ctx.strokeRect(half * cell, half * cell, cell, cell);
    const x = centre[0], row = centre[1], y = data.h - 1 - row;
    readout.textContent =
      `pixel x=${x}, y=${y} (GL window coordinates)${data.worst && x === data.worst[0] && row === data.worst[1] ? "  ← worst" : ""}\n` +
      `expected  ${fmt(data.expected[row][x])}\nobserved  ${fmt(data.observed[row][x])}\n` +
      `limit L   ${fmt(data.limit[row][x])}\n` +
      `|diff|/L  ${data.ratio[row][x] === null ? "not judged" : data.ratio[row][x].toFixed(3)}`;
    mag.dataset.x = x; mag.dataset.y = y;
  };
  which.addEventListener("change", draw);
  document.querySelectorAll(`img.px[data-case="${id}"]`).forEach((img) => {
    img.addEventListener("mousemove", (e) => {
      const rect = img.getBoundingClientRect();
      centre = [Math.min(data.w - 1, Math.floor((e.clientX - rect.left) / rect.width * data.w)),
                Math.min(data.h - 1, Math.floor((e.clientY - rect.top) / rect.height * data.h))];
      draw();
    });
  });
  mag.querySelector("button.to-worst").addEventListener("click", () => {
    if (data.worst) centre = data.worst.slice();
    draw();
  });
  draw();
  mag.dataset.ready = "yes";
}

window.addEventListener("load", markImages);
document.addEventListener("DOMContentLoaded", () => {
  setupFilters();
  document.querySelectorAll(".compare").forEach(setupCompare);
  document.querySelectorAll(".magnifier").forEach(setupMagnifier);
});
