// Several runs on one convergence chart: each run's best-so-far as a thin line and, grouped
// by a setting or a campaign cell, each group's mean best-so-far with its 95 % band (from
// three runs on, as the report draws it). "?name=A&name=B&group=object", or a campaign's
// optimizations by cell: "?campaign=C&group=cell"; polled every 2 s.
"use strict";

(() => {
  const { api, charts, download, element, format, poll, Table } = dashboard;
  const params = new URLSearchParams(window.location.search);
  const names = params.getAll("name");
  const chosen = () => params.get("group") || "run";
  const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b"];
  const library = charts();
  let chart = null;
  let shown = null; // the JSON text of the view on the page
  const selector = document.getElementById("grouping");
  selector.addEventListener("change", () => {
    params.set("group", selector.value);
    history.replaceState(null, "", `?${params}`);
    shown = null;
    refresh();
  });
  const campaign = params.get("campaign");
  const query = () => [...names.map((n) => `name=${encodeURIComponent(n)}`),
                       ...(campaign ? [`campaign=${encodeURIComponent(campaign)}`] : [])]
    .join("&");
  const runNames = (view) => view.runs.map((r) => `name=${encodeURIComponent(r.name)}`)
    .join("&");
  let last = null;
  document.getElementById("download-csv").addEventListener("click", () =>
    download(`api/trials.csv?${runNames(last)}`, "trials.csv"));
  const table = new Table(document.getElementById("compared"));
  const COLUMNS = [
    { key: "name", label: "run", cell: (name) => element("a", {
      href: `run?name=${encodeURIComponent(name)}`, text: name }) },
    { key: "object", label: "object" }, { key: "mode", label: "mode" },
    { key: "strategy", label: "strategy" }, { key: "group", label: "group" },
    { key: "trials", label: "trials" }, { key: "best", label: "best y", cell: format },
  ];

  // A group's mean, its band's lower edge (invisible) and the band's width stacked on it.
  function groupSeries(group, color, at) {
    const mean = { name: `${group.label} (n=${group.n_runs})`, type: "line", symbol: "none",
                   color, lineStyle: { width: 3 }, z: 4,
                   data: group.points.map((p) => [p[0], p[1]]) };
    if (!group.band) return [mean];
    const edge = { name: mean.name, type: "line", stack: `band-${at}`, symbol: "none",
                   silent: true, color, lineStyle: { opacity: 0 } };
    return [mean,
            { ...edge, data: group.points.map((p) => [p[0], p[2]]) },
            { ...edge, data: group.points.map((p) => [p[0], p[3] - p[2]]),
              areaStyle: { color, opacity: 0.15 } }];
  }

  function plot(view) {
    const grouped = view.groups.length > 0;
    const labels = [...new Set(view.runs.map((r) => r.group))];
    const colorOf = (label) => COLORS[labels.indexOf(label) % COLORS.length];
    const runs = view.runs.map((run) => ({
      name: grouped ? run.group : run.name, type: "line", step: "end", symbol: "none",
      color: colorOf(run.group), lineStyle: { width: grouped ? 1 : 2,
                                              opacity: grouped ? 0.35 : 1 },
      data: run.best_so_far.map((y, trial) => [trial, y]) }));
    const groups = view.groups.flatMap((group, at) =>
      groupSeries(group, colorOf(group.label), at));
    chart.setOption({
      animation: false,
      grid: { left: 56, right: 16, top: 40, bottom: 40 },
      legend: { top: 0, type: "scroll" },
      tooltip: { trigger: "axis" },
      xAxis: { type: "value", name: "trial #", nameLocation: "middle", nameGap: 26, min: 0,
               minInterval: 1 },
      yAxis: { type: "value", name: "best y so far", nameLocation: "middle", nameGap: 36 },
      series: [...runs, ...groups],
    }, { notMerge: true });
  }

  async function refresh() {
    const view = await api(`api/compare?${query()}&group=${encodeURIComponent(chosen())}`);
    const text = JSON.stringify(view);
    if (text === shown) return;
    if (!selector.options.length) {
      selector.replaceChildren(...view.groupings.map((value) =>
        element("option", { value, text: value === "run" ? "nothing (each run)" : value })));
    }
    selector.value = view.grouping;
    await library;
    if (chart === null) {
      chart = echarts.init(document.getElementById("comparison"));
      window.addEventListener("resize", () => chart.resize());
    }
    plot(view);
    last = view;
    table.update(COLUMNS, view.runs.map((run) => [
      run.name, run.object, run.mode, run.strategy, run.group, run.best_so_far.length,
      run.best_so_far.length ? run.best_so_far[run.best_so_far.length - 1] : null]));
    shown = text;
    document.body.dataset.compared = `${view.runs.length}:${view.grouping}`;
  }
  poll(refresh, () => 2000);
})();
