// One run: its answer (the grasp to execute, with its pose, lifts and interval; the best-y
// trial beside it), facts, convergence, pose-space coverage, parameter importance and slice
// plots (drawn by run_charts.js), picture of the best grasp, robustness check and trial table,
// each executed trial's picture on demand; polled every second while the run runs.
"use strict";

(() => {
  const { api, charts: chartLibrary, download, element, engineName, format, imageUrl, poll,
          state, when, Table } = dashboard;
  const name = new URLSearchParams(window.location.search).get("name") || "";
  const query = `name=${encodeURIComponent(name)}`;
  document.title = `${name} · graspbo dashboard`;
  document.getElementById("run-name").textContent = name;

  const library = chartLibrary(); // loads while the run's first data is fetched
  let convergence = null;
  let coverage = null;
  let importance = null;
  let slices = [];

  async function charts() {
    await library;
    if (convergence === null) {
      convergence = echarts.init(document.getElementById("convergence"));
      coverage = echarts.init(document.getElementById("coverage"));
      importance = echarts.init(document.getElementById("importance"));
      window.addEventListener("resize", () => {
        [convergence, coverage, importance, ...slices].forEach((chart) => chart.resize());
      });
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
  document.getElementById("download-summary").addEventListener("click", () =>
    download(`api/summary?${query}`, `${name.replaceAll("/", "_")}-summary.json`));
  document.getElementById("download-trials").addEventListener("click", () =>
    download(`api/trials.csv?${query}`, `${name.replaceAll("/", "_")}-trials.csv`));

  let known = null;
  let live = true; // the run's process still works on it
  let pictureShown = false;
  let last = null; // the trials view last received
  let trials = null; // its columns as the charts take them
  let plotted = null; // the answer trial the convergence chart marks
  let yOf = new Map(); // trial index -> y
  let noPicture = new Set(); // trials that cannot be pictured
  let picturesProblem = null; // why no trial of the run can be pictured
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
  // A trial's number, with its picture button when a picture of it can exist.
  const indexCell = (value) => element("span", { class: "index" },
    picturesProblem === null && !noPicture.has(value)
      ? [String(value), " ", pictureButton(value)] : [String(value)]);
  function attemptMark(attempt) {
    const why = attempt.success ? "lifted" : `failed: ${attempt.reason || "no lift"}`;
    return element("span", { class: `attempt ${attempt.success ? "lifted" : "dropped"}`,
                             title: `attempt ${attempt.attempt}: ${why}`,
                             text: attempt.success ? "✓" : "✗" });
  }
  // The check's candidates; the answer's row is marked (the store's answer, which is the
  // check's once it finished).
  function showRobustness(check, answer) {
    document.getElementById("robustness-section").hidden = check === null;
    if (check === null) return;
    const chosen = answer && answer.source === "robustness_check" ? answer.trial : check.answer;
    // A check that lifts in the other engine too makes every candidate's attempts twice.
    const other = check.other_engine ? engineName(check.other_engine) : null;
    const worlds = other ? 2 : 1;
    const tried = check.candidates.reduce(
      (n, c) => n + c.tried + (c.other ? c.other.tried : 0), 0);
    const planned = check.candidates.length * (check.attempts || 0) * worlds;
    document.getElementById("robustness-state").textContent = check.status === "finished"
      ? `(${check.candidates.length} candidates × ${check.attempts} perturbed lifts`
        + (other ? ` here and in ${other})` : ")")
      : `(${check.status}: ${tried} of ${planned} lifts)`;
    document.getElementById("robustness-perturbation").textContent =
      `Each candidate is lifted ${check.attempts} times, each attempt perturbed afresh: `
      + `${check.perturbation}.`
      + (other ? ` Then as often in ${other} (${check.other_world}); the answer has the most`
                 + " lifts in both engines together." : "")
      + " A candidate whose hand starts inside the object comes after every one that starts"
      + " clear of it."
      + (check.reach_draws ? ` Among candidates that lift as often, the answer is the one the`
         + ` feasibility check still accepts at more of ${check.reach_draws} further perturbed`
         + " placements (nothing executed)." : "");
    const labels = ["candidate", "y", "start", "lifts", "lift rate, 95 %", "attempts"];
    if (other) labels.push(`in ${other}`, `attempts in ${other}`);
    labels.push("reached");
    const head = element("tr", {}, [...labels, ""].map((label) => element("th", { text: label })));
    const percent = (rate) => Math.round(100 * rate);
    const interval = (c) => c.rate_interval === null ? "–"
      : `${percent(c.rate_interval[0])}–${percent(c.rate_interval[1])} %`;
    const elsewhere = (c) => !other ? [] : [
      element("td", { class: "num", text: c.other ? `${c.other.lifts} of ${c.other.tried}` : "–" }),
      element("td", {}, c.other ? c.other.attempts.map(attemptMark) : []),
    ];
    const rows = check.candidates.map((c) => element("tr",
      c.trial === chosen ? { class: "answer" } : {}, [
        element("td", {}, [indexCell(c.trial)]),
        element("td", { class: "num", text: format(yOf.get(c.trial)) }),
        element("td", { text: c.colliding_links
          ? `${c.colliding_links} link${c.colliding_links === 1 ? "" : "s"} in the object`
          : "clear" }),
        element("td", { class: "num", text: `${c.lifts} of ${c.tried}` }),
        element("td", { class: "num", text: interval(c) }),
        element("td", {}, c.attempts.map(attemptMark)),
        ...elsewhere(c),
        element("td", { class: "num", text: c.reached === null || c.reached === undefined
          ? "–" : `${c.reached} of ${check.reach_draws}` }),
        element("td", {}, c.trial === chosen
          ? [element("span", { class: "state finished", text: "answer" })] : []),
      ]));
    document.getElementById("robustness").replaceChildren(
      element("table", {}, [element("thead", {}, [head]), element("tbody", {}, rows)]));
    let conclusion = "";
    if (check.summary) conclusion = `Answer: ${check.summary}.`;
    else if (!check.candidates.length) conclusion = "No grasp touched the object.";
    else if (chosen !== null) conclusion = `Answer: trial #${chosen}.`;
    document.getElementById("robustness-summary").textContent = conclusion;
  }

  const percent = (rate) => Math.round(100 * rate);
  const vector = (values) => `(${values.map((v) => format(v)).join(", ")})`;
  const fact = ([label, value]) =>
    element("div", {}, [element("dt", { text: label }), element("dd", {}, [value])]);

  // The grasp to execute first: trial, y, lifts and interval, pose; the best-y trial second,
  // with its lifts when the check lifted it too.
  function showAnswer(answer, check) {
    document.getElementById("answer-section").hidden = answer === null;
    if (answer === null) return;
    const checked = answer.source === "robustness_check";
    document.getElementById("answer-source").textContent = checked
      ? "(chosen by the robustness check)"
      : `(the best-y trial; ${answer.note || "no robustness check"})`;
    let line = `trial #${answer.trial} (${answer.phase}), y ${format(answer.y)}`;
    if (checked) {
      const [low, high] = answer.lift_rate_interval;
      const [verb, rate] = answer.test === "transport" ? ["carried", "carry"] : ["lifts", "lift"];
      line += `, ${verb} ${answer.lifts} of ${answer.attempts} `
              + `(${rate} rate ${percent(low)}–${percent(high)} % at 95 %)`;
      if (answer.other_engine) {
        line += `; ${answer.other_lifts} of ${answer.other_attempts} in `
                + engineName(answer.other_engine);
      }
      // no candidate started clear of the object
      const links = answer.colliding_links;
      if (links) line += `; starts with ${links} hand link${links === 1 ? "" : "s"} in the object`;
      if (answer.reached !== null && answer.reached < answer.reach_draws) {
        line += `; reached at ${answer.reached} of ${answer.reach_draws} other placements`;
      }
    }
    document.getElementById("answer-line").textContent = line;
    const pose = answer.pose;
    const given = Object.keys(pose.params || {});
    const order = trials ? trials.names.filter((key) => given.includes(key)) : [];
    const params = [...order, ...given.filter((key) => !order.includes(key))]
      .map((key) => `${key} ${format(pose.params[key])}`).join(", ");
    document.getElementById("answer-pose").replaceChildren(...[
      ["position (m)", pose.position ? vector(pose.position) : "not stored"],
      ["quaternion (x, y, z, w)", pose.quaternion ? vector(pose.quaternion) : "not stored"],
      ["parameters", params || "not stored"],
    ].map(fact));
    const best = answer.best_y;
    const lifted = check && check.candidates.find((c) => c.trial === best.trial);
    let second = "";
    if (best.trial === answer.trial) {
      if (checked) second = `It is also the best-y trial (y ${format(best.y)}).`;
    } else {
      second = `best y ${format(best.y)} (trial #${best.trial}), `
               + (lifted ? `lifted ${lifted.lifts} of ${lifted.tried} in the check`
                         : "not checked");
    }
    document.getElementById("answer-best").textContent = second;
  }

  // The answer's lift in the other physics engine, as the run's summary says it.
  function showCrossCheck(text) {
    const line = document.getElementById("answer-cross");
    line.hidden = !text;
    line.textContent = text ? `Cross-check: ${text}.` : "";
  }

  function facts(view) {
    const run = view.run;
    const items = [
      ["state", state(run.state, run.state_text)], ["kind", run.kind],
      ["trials", String(last ? last.n_trials : run.n_trials)],
      ["seed", run.seed === null ? "" : String(run.seed)], ["created", when(run.created)],
      ["finished", when(run.finished)], ["code", run.code_version],
    ];
    for (const key of ["object", "mode", "strategy", "objective", "optimizer"]) {
      if (typeof run.config[key] === "string") items.push([key, run.config[key]]);
    }
    if (view.campaign) {
      items.push(["campaign", element("a", {
        href: `campaign?name=${encodeURIComponent(view.campaign)}`, text: view.campaign })]);
    }
    document.getElementById("facts").replaceChildren(...items.map(fact));
  }

  // The trials' columns as the charts take them.
  function columnsOf(view) {
    const { columns, rows } = view.table;
    const at = (key) => columns.findIndex((c) => c.key === key);
    const xAt = columns.flatMap((c, i) => (c.group === "parameter" ? [i] : []));
    const infeasible = new Set(view.infeasible);
    return {
      indices: rows.map((row) => row[at("index")]),
      ys: rows.map((row) => row[at("y")]),
      infeasible: rows.map((row) => infeasible.has(row[at("failure")])),
      names: xAt.map((i) => columns[i].label),
      xs: rows.map((row) => xAt.map((i) => row[i])),
    };
  }

  // One small chart per parameter: y against it.
  function plotSlices() {
    if (slices.length !== trials.names.length) {
      slices.forEach((chart) => chart.dispose());
      const boxes = trials.names.map(() => element("div", { class: "chart" }));
      document.getElementById("slices").replaceChildren(...boxes);
      slices = boxes.map((box) => echarts.init(box));
    }
    slices.forEach((chart, at) => runCharts.slice(chart, trials, at));
  }

  // The importance is fitted anew for a grown run at most every 15 s while it runs.
  let importanceAt = { trials: -1, time: 0 };
  async function showImportance() {
    const due = known !== importanceAt.trials
                && (!live || performance.now() - importanceAt.time > 15000);
    if (!due || known < 2) return;
    importanceAt = { trials: known, time: performance.now() };
    const shares = await api(`api/importance?${query}`);
    document.getElementById("importance-section").hidden = false;
    document.getElementById("importance-note").textContent = shares.problem
      ? `(${shares.problem})`
      : `(variance share of each parameter's main effect in a GP of ${shares.n_trials} `
        + "trials, fANOVA-style; beside it y against each parameter)";
    if (!shares.problem) runCharts.importance(importance, shares);
    plotSlices();
    document.body.dataset.importance = String(known);
  }

  async function showPicture(view) {
    if (!view.picture || pictureShown) return;
    pictureShown = true;
    document.getElementById("picture").src = await imageUrl(`api/picture?${query}`);
    document.getElementById("picture-section").hidden = false;
  }

  async function refresh() {
    const view = await api(`api/run?${query}${known === null ? "" : `&known=${known}`}`);
    live = view.run.state === "running";
    picturesProblem = view.pictures;
    const note = document.getElementById("no-pictures");
    note.hidden = picturesProblem === null;
    note.textContent = picturesProblem ? `No trial pictures: ${picturesProblem}.` : "";
    const answer = view.answer;
    if (view.changed) {
      last = view.trials;
      known = last.n_trials;
      trials = columnsOf(last);
      failureAt = last.table.columns.findIndex((c) => c.key === "failure");
      yOf = new Map(trials.indices.map((index, i) => [index, trials.ys[i]]));
      noPicture = new Set(last.no_picture);
      await charts();
      runCharts.coverage(coverage, trials);
      if (!table.sort) table.sort = { key: "index", direction: 1 };
      table.update(last.table.columns.map((c) => (c.key === "index"
        ? { ...c, cell: indexCell } : c)), last.table.rows);
    }
    const marked = answer === null ? null : `${answer.source}:${answer.trial}`;
    if (view.changed || marked !== plotted) {
      runCharts.convergence(convergence, trials, last.convergence, answer);
      plotted = marked;
    }
    facts(view);
    showAnswer(answer, view.robustness);
    showCrossCheck(view.cross_check);
    showRobustness(view.robustness, answer);
    await showPicture(view);
    if (!document.body.dataset.trials) performance.mark("dashboard-drawn"); // for bench/
    document.body.dataset.trials = String(known);
    await showImportance();
  }

  poll(refresh, () => (live ? 1000 : 5000));
})();
