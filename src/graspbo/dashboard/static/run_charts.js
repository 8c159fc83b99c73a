// The charts of a run's page: convergence (executed grasps and infeasible poses apart, the
// answer starred), pose-space coverage (parallel coordinates coloured by y), the parameters'
// importance and the slice plots (y against each parameter). Each takes an ECharts instance
// and the run's trials as `trials` ({indices, ys, infeasible: [bool], names, xs: [[x]]}).
"use strict";

const runCharts = (() => {
  const { format, valueRange } = dashboard;
  const EXECUTED = "#1f77b4";
  const INFEASIBLE = "#7a8699";
  const ANSWER = "#2ca02c";
  const INFEASIBLE_SYMBOL = "triangle";

  // The trials split into executed grasps and infeasible poses, as [x, y] points.
  function split(trials, x) {
    const executed = [];
    const infeasible = [];
    trials.ys.forEach((y, i) => (trials.infeasible[i] ? infeasible : executed).push([x(i), y]));
    return { executed, infeasible };
  }

  function pointSeries(points) {
    const large = true; // thousands of trials draw fast, without a hover per point
    return [
      { name: "executed grasp", type: "scatter", symbolSize: 5, color: EXECUTED, large,
        largeThreshold: 2000, data: points.executed },
      { name: "infeasible pose", type: "scatter", symbol: INFEASIBLE_SYMBOL, symbolSize: 8,
        color: INFEASIBLE, large, largeThreshold: 2000, data: points.infeasible },
    ];
  }

  function convergence(chart, trials, curve, answer) {
    const { indices, ys } = trials;
    const nInit = Math.min(curve.n_init, ys.length);
    const [executed, infeasible] = pointSeries(split(trials, (i) => indices[i]));
    executed.markArea = nInit ? { silent: true, itemStyle: { color: "rgba(0,0,0,0.06)" },
                                  data: [[{ xAxis: 0, name: "initial design" },
                                          { xAxis: nInit - 0.5 }]] } : undefined;
    executed.markLine = { silent: true, symbol: "none", label: { show: false },
                          lineStyle: { type: "dashed", color: "#888" }, data: [{ yAxis: 0.5 }] };
    const chosen = answer === null ? [] : [[answer.trial, answer.y]];
    chart.setOption({
      animation: false,
      grid: { left: 48, right: 16, top: 30, bottom: 40 },
      legend: { top: 0 },
      tooltip: { trigger: "item",
                 formatter: (item) => `${item.seriesName}: trial #${item.value[0]}, `
                                      + `y ${format(item.value[1])}` },
      xAxis: { type: "value", name: "trial #", nameLocation: "middle", nameGap: 26, min: 0,
               max: Math.max(indices.length ? indices[indices.length - 1] : 0, 1),
               minInterval: 1 },
      yAxis: { type: "value", name: "y" },
      series: [
        executed, infeasible,
        { name: "best so far", type: "line", step: "end", showSymbol: false, color: "#d62728",
          lineStyle: { width: 2 }, data: curve.best_so_far },
        { name: answer && answer.source === "robustness_check" ? "answer (checked)"
            : "answer (best y)", type: "scatter", symbol: "diamond", symbolSize: 15, z: 5,
          color: ANSWER, itemStyle: { borderColor: "#fff", borderWidth: 1 }, data: chosen },
      ],
    }, { replaceMerge: ["series"] });
  }

  // The objective's axis is "objective y": the pose space has a parameter named y too.
  function coverage(chart, trials) {
    const { names, xs, ys } = trials;
    const axes = names.map((label, dim) => ({ dim, name: label }));
    axes.push({ dim: names.length, name: "objective y" });
    const [low, high] = valueRange(ys);
    chart.setOption({
      animation: false,
      parallel: { left: 40, right: 110, top: 30, bottom: 30 },
      parallelAxis: axes,
      visualMap: { type: "continuous", dimension: names.length, min: low, max: high,
                   calculable: true, orient: "vertical", right: 4, top: "middle",
                   itemHeight: 140, precision: 2,
                   inRange: { color: ["#d0d7e5", "#f1a340", "#b2182b"] } },
      series: [{ name: "trials", type: "parallel", lineStyle: { width: 1, opacity: 0.55 },
                 progressive: 1000, progressiveThreshold: 2000,
                 data: xs.map((x, i) => [...x, ys[i]]) }],
    }, { replaceMerge: ["series", "parallelAxis"] });
  }

  // The variance share of each parameter's main effect, and what interactions leave.
  function importance(chart, shares) {
    const bars = shares.parameters.map((p) => ({ name: p.name, value: p.share }));
    bars.push({ name: "interactions", value: shares.interactions,
                itemStyle: { color: INFEASIBLE } });
    chart.setOption({
      animation: false,
      grid: { left: 90, right: 40, top: 10, bottom: 36 },
      tooltip: { trigger: "item", formatter: (item) => `${item.name}: `
                                                       + `${Math.round(100 * item.value)} %` },
      xAxis: { type: "value", min: 0, max: 1, name: "share of the variance of y",
               nameLocation: "middle", nameGap: 24 },
      yAxis: { type: "category", inverse: true, data: bars.map((b) => b.name) },
      series: [{ name: "variance share", type: "bar", color: EXECUTED, data: bars,
                 label: { show: true, position: "right",
                          formatter: (item) => `${Math.round(100 * item.value)} %` } }],
    }, { notMerge: true });
  }

  // y against one parameter, executed grasps and infeasible poses apart.
  function slice(chart, trials, at) {
    const points = split(trials, (i) => trials.xs[i][at]);
    chart.setOption({
      animation: false,
      title: { text: trials.names[at], left: "center", top: 0, textStyle: { fontSize: 12 } },
      grid: { left: 40, right: 10, top: 22, bottom: 22 },
      tooltip: { trigger: "item", formatter: (item) => `${trials.names[at]} `
                 + `${format(item.value[0])}: y ${format(item.value[1])}` },
      xAxis: { type: "value", scale: true },
      yAxis: { type: "value" },
      series: pointSeries(points),
    }, { notMerge: true });
  }

  return { convergence, coverage, importance, slice };
})();
