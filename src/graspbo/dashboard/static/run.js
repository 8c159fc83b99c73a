// One run: its facts, convergence plot, pose-space coverage (parallel coordinates), picture of
// the best grasp, robustness check and trial table, each trial's picture on demand; polled
// every second while the run runs.
"use strict";

(() => {
  const { api, charts: chartLibrary, element, format, imageUrl, poll, state, Table } = dashboard;
  const name = new URLSearchParams(window.location.search).get("name") || "";
  const query = `name=${encodeURIComponent(name)}`;
  document.title = `${name} · graspbo dashboard`;
  document.getElementById("run-name").textContent = name;

  const library = chartLibrary(); // loads while the run's first data is fetched
  let convergence = null;
  let coverage = null;

  async function charts() {
    await library;
    if (convergence === null) {
      convergence = echarts.init(document.getElementById("convergence"));
      coverage = echarts.init(document.getElementById("coverage"));
      window.addEventListener("resize", () => { convergence.resize(); coverage.resize(); });
    }
  }

  const table = new Table(document.getElementById("trials"));
  document.getElementById("trials-filter").addEventListener("input", (event) => {
    table.setText(event.target.value);
  });
  let failureAt = -1;
  document.getElementById("trials-outcome").addEventListener("change", (event) => {
    const choice = event.target.value;
    table.setFilter(choice === "all" ? null
      : (row) => (row[failureAt] === null) === (choice === "ok"));
  });

  let known = null;
  let status = "running";
  let pictureShown = false;
  let last = null; // the trials view last received
  let yOf = new Map(); // trial index -> y
  // The picture of one trial, rendered by the run's simulator, in a dialog; the answer of the
  // last click wins over slower ones.
  const dialog = document.getElementById("trial-picture");
  const dialogImage = document.getElementById("trial-picture-image");
  const dialogStatus = document.getElementById("trial-picture-status");
  let asked = 0;
  async function showTrialPicture(index) {
    const ticket = ++asked;
    document.getElementById("trial-picture-title").textContent = `Trial #${index}`;
    dialogStatus.textContent = "rendering in the simulator…";
    dialogImage.hidden = true;
    if (!dialog.open) dialog.showModal();
    try {
      const url = await imageUrl(
        `runs/${encodeURIComponent(name)}/trials/${index}/picture.png`);
      if (ticket !== asked) { URL.revokeObjectURL(url); return; }
      if (dialogImage.src) URL.revokeObjectURL(dialogImage.src);
      dialogImage.src = url;
      await dialogImage.decode();
      dialogImage.hidden = false;
      dialogStatus.textContent =
        `y ${format(yOf.get(index))}; the trial's pose executed again in a fresh simulator`;
    } catch (error) {
      if (ticket !== asked) return;
      dialogStatus.textContent = error.message.startsWith("no picture")
        ? error.message : `no picture: ${error.message}`;
    }
  }
  function pictureButton(index) {
    const button = element("button", { type: "button", class: "picture",
                                       title: `picture of trial #${index}`,
                                       "aria-label": `picture of trial #${index}`,
                                       text: "picture" });
    button.addEventListener("click", () => showTrialPicture(index));
    return button;
  }
  const indexCell = (value) => element("span", { class: "index" },
                                       [String(value), " ", pictureButton(value)]);
  function attemptMark(attempt) {
    const why = attempt.success ? "lifted" : `failed: ${attempt.reason || "no lift"}`;
    return element("span", { class: `attempt ${attempt.success ? "lifted" : "dropped"}`,
                             title: `attempt ${attempt.attempt}: ${why}`,
                             text: attempt.success ? "✓" : "✗" });
  }
  function showRobustness(check) {
    document.getElementById("robustness-section").hidden = check === null;
    if (check === null) return;
    const tried = check.candidates.reduce((n, c) => n + c.tried, 0);
    const planned = check.candidates.length * (check.attempts || 0);
    document.getElementById("robustness-state").textContent = check.status === "finished"
      ? `(${check.candidates.length} candidates × ${check.attempts} perturbed lifts)`
      : `(${check.status}: ${tried} of ${planned} lifts)`;
    document.getElementById("robustness-perturbation").textContent =
      `Each candidate is lifted ${check.attempts} times, each attempt perturbed afresh: `
      + `${check.perturbation}.`;
    const head = element("tr", {}, ["candidate", "y", "lifts", "lift rate, 95 %", "attempts", ""]
      .map((label) => element("th", { text: label })));
    const percent = (rate) => Math.round(100 * rate);
    const interval = (c) => c.rate_interval === null ? "–"
      : `${percent(c.rate_interval[0])}–${percent(c.rate_interval[1])} %`;
    const rows = check.candidates.map((c) => element("tr",
      c.trial === check.answer ? { class: "answer" } : {}, [
        element("td", {}, [indexCell(c.trial)]),
        element("td", { class: "num", text: format(yOf.get(c.trial)) }),
        element("td", { class: "num", text: `${c.lifts} of ${c.tried}` }),
        element("td", { class: "num", text: interval(c) }),
        element("td", {}, c.attempts.map(attemptMark)),
        element("td", {}, c.trial === check.answer
          ? [element("span", { class: "state finished", text: "answer" })] : []),
      ]));
    document.getElementById("robustness").replaceChildren(
      element("table", {}, [element("thead", {}, [head]), element("tbody", {}, rows)]));
    let conclusion = "";
    if (check.summary) conclusion = `Answer: ${check.summary}.`;
    else if (!check.candidates.length) conclusion = "No force-closure grasp to check.";
    else if (check.status === "finished") {
      conclusion = "The chosen answer is not known: the run's summary.json is missing.";
    }
    document.getElementById("robustness-summary").textContent = conclusion;
  }

  function facts(run, trials) {
    const best = trials.best;
    const items = [
      ["state", state(run.status)], ["kind", run.kind], ["trials", String(trials.n_trials)],
      ["best y", best ? `${format(best.y)} (trial #${best.index})` : "none yet"],
      ["seed", run.seed === null ? "" : String(run.seed)], ["created", run.created],
      ["finished", run.finished || ""], ["code", run.code_version],
    ];
    for (const key of ["object", "mode", "objective", "optimizer"]) {
      if (typeof run.config[key] === "string") items.push([key, run.config[key]]);
    }
    document.getElementById("facts").replaceChildren(...items.map(([label, value]) =>
      element("div", {}, [element("dt", { text: label }), element("dd", {}, [value])])));
  }

  function plotConvergence(view, indices, ys) {
    const nInit = Math.min(view.convergence.n_init, ys.length);
    convergence.setOption({
      animation: false,
      grid: { left: 48, right: 16, top: 30, bottom: 40 },
      legend: { top: 0 },
      tooltip: { trigger: "axis" },
      xAxis: { type: "value", name: "trial #", nameLocation: "middle", nameGap: 26, min: 0,
               max: Math.max(indices.length ? indices[indices.length - 1] : 0, 1),
               minInterval: 1 },
      yAxis: { type: "value", name: "y" },
      series: [
        { name: "y per trial", type: "scatter", symbolSize: 5, color: "#1f77b4", large: true,
          largeThreshold: 2000,
          data: ys.map((y, i) => [indices[i], y]),
          markArea: nInit ? { silent: true, itemStyle: { color: "rgba(0,0,0,0.06)" },
                              data: [[{ xAxis: 0, name: "initial design" },
                                      { xAxis: nInit - 0.5 }]] } : undefined,
          markLine: { silent: true, symbol: "none", lineStyle: { type: "dashed", color: "#888" },
                      data: [{ yAxis: 0.5 }], label: { show: false } } },
        { name: "best so far", type: "line", step: "end", showSymbol: false, color: "#d62728",
          lineStyle: { width: 2 }, data: view.convergence.best_so_far },
      ],
    }, { replaceMerge: ["series"] });
  }

  function plotCoverage(view, ys) {
    const { columns, rows } = view.table;
    const xAt = columns.flatMap((c, i) => (c.group === "parameter" ? [i] : []));
    const yAt = columns.findIndex((c) => c.key === "y");
    const axes = xAt.map((at, dim) => ({ dim, name: columns[at].label }));
    axes.push({ dim: xAt.length, name: "y" });
    const high = ys.reduce((a, b) => Math.max(a, b), ys.length ? -Infinity : 1);
    const low = ys.reduce((a, b) => Math.min(a, b), ys.length ? Infinity : 0);
    coverage.setOption({
      animation: false,
      parallel: { left: 40, right: 110, top: 30, bottom: 30 },
      parallelAxis: axes,
      visualMap: { type: "continuous", dimension: xAt.length, min: low,
                   max: high > low ? high : low + 1, calculable: true, orient: "vertical", right: 4, top: "middle",
                   itemHeight: 140, precision: 2,
                   inRange: { color: ["#d0d7e5", "#f1a340", "#b2182b"] } },
      series: [{ name: "trials", type: "parallel", lineStyle: { width: 1, opacity: 0.55 },
                 progressive: 1000, progressiveThreshold: 2000,
                 data: rows.map((row) => [...xAt.map((at) => row[at]), row[yAt]]) }],
    }, { replaceMerge: ["series", "parallelAxis"] });
  }

  async function showPicture(view) {
    if (!view.picture || pictureShown) return;
    pictureShown = true;
    document.getElementById("picture").src = await imageUrl(`api/picture?${query}`);
    document.getElementById("picture-section").hidden = false;
  }

  async function refresh() {
    const view = await api(`api/run?${query}${known === null ? "" : `&known=${known}`}`);
    status = view.run.status;
    if (view.changed) {
      last = view.trials;
      known = last.n_trials;
      const { columns, rows } = last.table;
      failureAt = columns.findIndex((c) => c.key === "failure");
      const yAt = columns.findIndex((c) => c.key === "y");
      const ys = rows.map((row) => row[yAt]);
      const indexAt = columns.findIndex((c) => c.key === "index");
      const indices = rows.map((row) => row[indexAt]);
      yOf = new Map(indices.map((index, i) => [index, ys[i]]));
      await charts();
      plotConvergence(last, indices, ys);
      plotCoverage(last, ys);
      if (!table.sort) table.sort = { key: "index", direction: 1 };
      table.update(columns.map((c) => (c.key === "index" ? { ...c, cell: indexCell } : c)),
                   rows);
    }
    facts(view.run, last);
    showRobustness(view.robustness);
    await showPicture(view);
    if (!document.body.dataset.trials) performance.mark("dashboard-drawn"); // for bench/
    document.body.dataset.trials = String(known);
  }

  poll(refresh, () => (status === "running" ? 1000 : 5000));
})();
