// One campaign: its settings and progress, the paper's table with every cell "ours (paper)",
// the paper's claims judged by the campaign, and its convergence bands (mean best-so-far with
// a 95 % band, per panel and line); polled every 2 s while the campaign runs.
"use strict";
(() => {
  const { api, charts, element, format, poll, state, when } = dashboard;
  const name = new URLSearchParams(window.location.search).get("name") || "";
  document.title = `${name} · graspbo dashboard`;
  document.getElementById("campaign-name").textContent = name;
  const library = charts(); // loads while the campaign's first data is fetched
  const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b"];
  const VERDICTS = { true: "agrees", false: "disagrees", null: "undecided" };
  let status = "running";
  let shown = null; // the JSON text of the view on the page
  let plots = [];

  function facts(view) {
    const settings = view.settings;
    const budget = `${settings.n_init} initial + ${settings.iterations} BO trials`;
    const preset = view.preset;
    const items = [
      ["state", state(view.state, view.state_text)],
      ["preset", preset ? `${settings.preset} (${preset.table}: ${preset.description})`
        : String(settings.preset)],
      ["budget", preset && (settings.n_init !== preset.n_init
                            || settings.iterations !== preset.iterations)
        ? `${budget} (paper: ${preset.n_init} + ${preset.iterations})` : budget],
      ["mode", settings.mode || "each cell's own"],
      ["optimizations", `${view.finished} of ${view.runs} finished`],
      ["trials", String(view.trials)],
      ["objects", view.objects.join(", ")],
      ["wall time", `${view.wall_time.toFixed(0)} s over ${view.sessions} invocation(s)`],
      ["seed", String(settings.seed)],
      ["created", when(view.created)],
      ["runs", element("span", {}, [
        element("a", { href: `./?campaign=${encodeURIComponent(name)}`,
                       text: "the campaign's runs" }), ", ",
        element("a", { href: `compare?campaign=${encodeURIComponent(name)}&group=cell`,
                       text: "compared by cell" })])],
    ];
    if (view.machine) {
      items.push(["machine", `${view.machine.cpu}, ${view.machine.cores} cores; `
                             + view.machine.backends.join(", ")]);
      if (view.machine.code.length) items.push(["code", view.machine.code.join(", ")]);
    }
    document.getElementById("facts").replaceChildren(...items.map(([label, value]) =>
      element("div", {}, [element("dt", { text: label }), element("dd", {}, [value])])));
  }

  // "0.512 (0.640)", "3/5 (1/5)", "– (0.640)": ours, then the paper's in a muted span; a
  // label ("Pringles (chips can)") stays as it is.
  const PAPER_CELL = /^([\d–]\S*) \(([^()]*)\)$/;
  function paperCell(text) {
    const found = PAPER_CELL.exec(text);
    if (!found) return element("td", { text });
    return element("td", { class: "num" }, [
      found[1], " ", element("span", { class: "paper", text: `(${found[2]})` })]);
  }

  // A column of "ours (paper)" cells is right-aligned, its header too, so that each header
  // stands over its own numbers (left-aligned, an object's name stood over the row labels).
  function showTable(table) {
    document.getElementById("table-section").hidden = table === null;
    if (table === null) return;
    document.getElementById("table-title").textContent = table.title;
    const numeric = table.header.map((_, at) => table.rows.some((row) =>
      PAPER_CELL.test(row[at] || "")));
    const head = element("thead", {}, [element("tr", {}, table.header.map((label, at) =>
      element("th", numeric[at] ? { class: "num", text: label } : { text: label })))]);
    const body = element("tbody", {}, table.rows.map((row) =>
      element("tr", {}, row.map(paperCell))));
    document.getElementById("paper-table").replaceChildren(
      element("table", { class: "paper-table" }, [head, body]));
    document.getElementById("table-note").textContent = table.note;
  }

  function showClaims(claims) {
    document.getElementById("claims-section").hidden = !claims || !claims.length;
    if (!claims) return;
    document.getElementById("claims").replaceChildren(...claims.map((claim) => {
      const verdict = VERDICTS[claim.agrees];
      return element("li", {}, [element("span", { class: `verdict ${verdict}`, text: verdict }),
                                " ", claim.statement, " ",
                                element("span", { class: "muted", text: `(${claim.evidence})` })]);
    }));
  }

  // One line's series: the mean, and with enough runs for a band its lower edge (invisible)
  // and its width stacked on it (the shaded band); one legend entry toggles all of them.
  function lineSeries(line, color, at) {
    const label = line.legend;
    const mean = { name: label, type: "line", symbol: "none", color, lineStyle: { width: 2 },
                   data: line.points.map((p) => p[1]) };
    if (!line.band) return [mean];
    const stack = `band-${at}`;
    const edge = { type: "line", stack, symbol: "none", silent: true, color,
                   lineStyle: { opacity: 0 } };
    return [
      mean,
      { ...edge, name: label, data: line.points.map((p) => p[2]) },
      { ...edge, name: label, data: line.points.map((p) => p[3] - p[2]),
        areaStyle: { color, opacity: 0.14 } },
    ];
  }

  function tooltip(panel) {
    return (items) => {
      const at = items[0].dataIndex;
      const lines = panel.lines.filter((line) => at < line.points.length).map((line) => {
        const [, mean, low, high] = line.points[at];
        return `${line.label}: ${format(mean)} [${format(low)}, ${format(high)}]`;
      });
      return [`trial #${at}`, ...lines].join("<br>");
    };
  }

  function plotPanel(chart, panel, ylabel) {
    const length = Math.max(...panel.lines.map((line) => line.points.length));
    const trials = Array.from({ length }, (_, i) => String(i)); // trial numbers start at 0
    const series = panel.lines.flatMap((line, at) =>
      lineSeries(line, COLORS[at % COLORS.length], at));
    const mean = series[0];
    mean.markLine = { silent: true, symbol: "none", label: { show: false },
                      lineStyle: { type: "dashed", color: "#888" }, data: [{ yAxis: 0.5 }] };
    if (panel.n_init > 0) {
      const last = String(Math.min(panel.n_init, length) - 1);
      mean.markArea = { silent: true, itemStyle: { color: "rgba(0,0,0,0.06)" },
                        data: [[{ xAxis: "0" }, { xAxis: last }]] };
    }
    chart.setOption({
      animation: false,
      title: { text: panel.title, left: "center", textStyle: { fontSize: 13 } },
      grid: { left: 56, right: 16, top: 64, bottom: 40 },
      legend: { top: 24, type: "scroll" },
      tooltip: { trigger: "axis", formatter: tooltip(panel) },
      xAxis: { type: "category", boundaryGap: false, data: trials, name: "trial #",
               nameLocation: "middle", nameGap: 26 },
      yAxis: { type: "value", min: 0, max: 1, name: ylabel, nameLocation: "middle",
               nameGap: 36 },
      series,
    }, { notMerge: true });
  }

  async function showConvergence(convergence) {
    const panels = convergence ? convergence.panels : [];
    document.getElementById("convergence-section").hidden = !panels.length;
    if (!panels.length) return;
    await library;
    if (plots.length !== panels.length) {
      plots.forEach((chart) => chart.dispose());
      const boxes = panels.map(() => element("div", { class: "chart" }));
      document.getElementById("panels").replaceChildren(...boxes);
      plots = boxes.map((box) => echarts.init(box));
    }
    panels.forEach((panel, at) => plotPanel(plots[at], panel, convergence.ylabel));
  }
  window.addEventListener("resize", () => plots.forEach((chart) => chart.resize()));

  async function refresh() {
    const view = await api(`api/campaign?name=${encodeURIComponent(name)}`);
    const text = JSON.stringify(view);
    if (text === shown) return;
    status = view.state;
    facts(view);
    showTable(view.table);
    showClaims(view.claims);
    const problem = document.getElementById("problem");
    problem.hidden = view.problem === null;
    problem.textContent = view.problem || "";
    await showConvergence(view.convergence);
    shown = text;
    document.body.dataset.campaign = `${view.finished}/${view.runs}`;
  }
  poll(refresh, () => (status === "running" ? 2000 : 10000));
})();
