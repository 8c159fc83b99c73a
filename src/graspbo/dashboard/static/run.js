// One run: its facts, convergence plot, pose-space coverage (parallel coordinates), picture of
// the best grasp and trial table; polled every second while the run runs.
"use strict";

(() => {
  const { api, element, format, imageUrl, poll, state, Table } = dashboard;
  const name = new URLSearchParams(window.location.search).get("name") || "";
  const query = `name=${encodeURIComponent(name)}`;
  document.title = `${name} · graspbo dashboard`;
  document.getElementById("run-name").textContent = name;

  const convergence = echarts.init(document.getElementById("convergence"));
  const coverage = echarts.init(document.getElementById("coverage"));
  window.addEventListener("resize", () => { convergence.resize(); coverage.resize(); });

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

  function facts(view) {
    const run = view.run;
    const best = view.best;
    const items = [
      ["state", state(run.status)], ["kind", run.kind], ["trials", String(run.n_trials)],
      ["best y", best ? `${format(best.y)} (trial ${best.index})` : "none yet"],
      ["seed", run.seed === null ? "" : String(run.seed)], ["created", run.created],
      ["finished", run.finished || ""], ["code", run.code_version],
    ];
    for (const key of ["object", "mode", "objective", "optimizer"]) {
      if (typeof run.config[key] === "string") items.push([key, run.config[key]]);
    }
    document.getElementById("facts").replaceChildren(...items.map(([label, value]) =>
      element("div", {}, [element("dt", { text: label }), element("dd", {}, [value])])));
  }

  function plotConvergence(view, ys) {
    const trial = ys.map((_, i) => i + 1);
    const nInit = Math.min(view.convergence.n_init, ys.length);
    convergence.setOption({
      animation: false,
      grid: { left: 48, right: 16, top: 30, bottom: 40 },
      legend: { top: 0 },
      tooltip: { trigger: "axis" },
      xAxis: { type: "value", name: "trial", nameLocation: "middle", nameGap: 26, min: 0.5,
               max: Math.max(ys.length, 1) + 0.5, minInterval: 1 },
      yAxis: { type: "value", name: "y" },
      series: [
        { name: "y per trial", type: "scatter", symbolSize: 5, color: "#1f77b4",
          data: ys.map((y, i) => [trial[i], y]),
          markArea: nInit ? { silent: true, itemStyle: { color: "rgba(0,0,0,0.06)" },
                              data: [[{ xAxis: 0.5, name: "initial design" },
                                      { xAxis: nInit + 0.5 }]] } : undefined,
          markLine: { silent: true, symbol: "none", lineStyle: { type: "dashed", color: "#888" },
                      data: [{ yAxis: 0.5 }], label: { show: false } } },
        { name: "best so far", type: "line", step: "end", showSymbol: false, color: "#d62728",
          lineStyle: { width: 2 }, data: view.convergence.best_so_far.map((b, i) => [trial[i], b]) },
      ],
    }, { replaceMerge: ["series"] });
  }

  function plotCoverage(view, ys) {
    const { columns, rows } = view.table;
    const xAt = columns.flatMap((c, i) => (c.group === "parameter" ? [i] : []));
    const yAt = columns.findIndex((c) => c.key === "y");
    const axes = xAt.map((at, dim) => ({ dim, name: columns[at].label }));
    axes.push({ dim: xAt.length, name: "y" });
    const high = ys.length ? Math.max(...ys) : 1;
    const low = ys.length ? Math.min(...ys) : 0;
    coverage.setOption({
      animation: false,
      parallel: { left: 40, right: 90, top: 30, bottom: 30 },
      parallelAxis: axes,
      visualMap: { type: "continuous", dimension: xAt.length, min: low, max: high > low ? high : low + 1,
                   calculable: true, orient: "vertical", right: 0, top: "middle",
                   itemHeight: 140, precision: 2,
                   inRange: { color: ["#d0d7e5", "#f1a340", "#b2182b"] } },
      series: [{ name: "trials", type: "parallel", lineStyle: { width: 1, opacity: 0.55 },
                 progressive: 2000, data: rows.map((row) => [...xAt.map((at) => row[at]), row[yAt]]) }],
    }, { replaceMerge: ["series", "parallelAxis"] });
  }

  async function showPicture(view) {
    if (!view.picture || pictureShown) return;
    pictureShown = true;
    document.getElementById("picture").src = await imageUrl(`api/picture?${query}`);
    document.getElementById("picture-section").hidden = false;
  }

  let last = null;

  async function refresh() {
    const view = await api(`api/run?${query}${known === null ? "" : `&known=${known}`}`);
    status = view.run.status;
    if (view.changed) {
      known = view.run.n_trials;
      const { columns, rows } = view.table;
      failureAt = columns.findIndex((c) => c.key === "failure");
      const yAt = columns.findIndex((c) => c.key === "y");
      const ys = rows.map((row) => row[yAt]);
      plotConvergence(view, ys);
      plotCoverage(view, ys);
      if (!table.sort) table.sort = { key: "index", direction: 1 };
      table.update(columns, rows);
      last = view;
    } else {
      last.run = view.run;
    }
    facts(last);
    await showPicture(view);
    document.body.dataset.trials = String(known);
  }

  poll(refresh, () => (status === "running" ? 1000 : 5000));
})();
