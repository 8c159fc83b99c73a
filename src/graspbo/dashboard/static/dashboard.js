// graspbo dashboard: what the pages share (API calls with the bearer token, downloads,
// polling, times and states as people read them, the colour range of y, the sortable and
// filterable table). Charts are drawn by the vendored ECharts library.
"use strict";

const dashboard = (() => {
  const TOKEN_KEY = "graspbo-dashboard-token";

  // A token passed as "#token=..." is kept for the tab and removed from the address bar.
  const fragment = new URLSearchParams(window.location.hash.slice(1));
  if (fragment.has("token")) {
    sessionStorage.setItem(TOKEN_KEY, fragment.get("token"));
    history.replaceState(null, "", window.location.pathname + window.location.search);
  }

  class Unauthorized extends Error {}

  function headers() {
    const token = sessionStorage.getItem(TOKEN_KEY);
    return token ? { Authorization: `Bearer ${token}` } : {};
  }

  function askToken() {
    const form = document.getElementById("token-form");
    form.hidden = false;
    form.onsubmit = (event) => {
      event.preventDefault();
      sessionStorage.setItem(TOKEN_KEY, form.elements.token.value.trim());
      form.hidden = true;
    };
  }

  async function fetchOk(path) {
    const response = await fetch(path, { headers: headers(), cache: "no-store" });
    if (response.status === 401) {
      askToken();
      throw new Unauthorized("this dashboard needs the service's bearer token");
    }
    if (!response.ok) {
      const body = await response.json().catch(() => ({}));
      throw new Error(body.detail || `${path}: HTTP ${response.status}`);
    }
    return response;
  }

  async function api(path) {
    return (await fetchOk(path)).json();
  }

  // An <img> cannot send the token, so pictures are fetched and shown from a blob.
  async function imageUrl(path) {
    return URL.createObjectURL(await (await fetchOk(path)).blob());
  }

  // Nor can a link: a download is fetched too, and saved from a blob as `file`.
  async function download(path, file) {
    const url = URL.createObjectURL(await (await fetchOk(path)).blob());
    const link = element("a", { href: url, download: file });
    document.body.append(link);
    link.click();
    link.remove();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  }

  // A stored ISO time as people read it, in UTC to the second: "2026-12-24 01:02:03 UTC".
  function when(iso) {
    if (!iso) return "";
    const time = new Date(iso);
    if (Number.isNaN(time.getTime())) return String(iso);
    return `${time.toISOString().slice(0, 19).replace("T", " ")} UTC`;
  }

  // The range a colour scale of the values `ys` spans: their [min, max]; when they are all
  // one value, half a unit either side of it, cut to [0, 1] when every value lies in it.
  function valueRange(ys) {
    if (!ys.length) return [0, 1];
    let low = ys.reduce((a, b) => Math.min(a, b));
    let high = ys.reduce((a, b) => Math.max(a, b));
    if (high > low) return [low, high];
    const unit = low >= 0 && high <= 1;
    [low, high] = [low - 0.5, high + 0.5];
    return unit ? [Math.max(low, 0), Math.min(high, 1)] : [low, high];
  }

  // The chart library, loaded on first use (while a page's first data is fetched).
  let library = null;
  function charts() {
    if (library === null) {
      library = new Promise((resolve, reject) => {
        const script = element("script", { src: "static/echarts.min.js" });
        script.onload = resolve;
        script.onerror = () => reject(new Error("cannot load the chart library"));
        document.head.append(script);
      });
    }
    return library;
  }
  // Call step() now and again after delay() milliseconds once it settled; show its errors.
  function poll(step, delay) {
    const status = document.getElementById("status");
    const again = async () => {
      try {
        await step();
        status.textContent = "";
      } catch (error) {
        status.textContent = error.message;
      }
      setTimeout(again, delay());
    };
    again();
  }

  function format(value) {
    if (value === null || value === undefined) return "";
    if (typeof value === "object") return JSON.stringify(value);
    if (typeof value === "number" && !Number.isInteger(value)) {
      return Math.abs(value) >= 1e4 || (value !== 0 && Math.abs(value) < 1e-3)
        ? value.toExponential(3) : value.toFixed(4);
    }
    return String(value);
  }

  function element(tag, attributes = {}, children = []) {
    const node = document.createElement(tag);
    for (const [key, value] of Object.entries(attributes)) {
      if (key === "text") node.textContent = value;
      else node.setAttribute(key, value);
    }
    for (const child of children) node.append(child);
    return node;
  }

  // A run's state ("running", "finished", "failed", "interrupted", "stale") as a badge; its
  // phrase ("stale since ...") as the badge's title and beside it when it says more.
  function state(label, text = "") {
    const badge = element("span", { class: `state ${label}`, text: label });
    if (!text || text === label) return badge;
    badge.title = text;
    return element("span", {}, [badge, " ", element("span", { class: "muted", text })]);
  }

  // Nulls sort last either way; numbers numerically, anything else as text.
  function compare(a, b) {
    if (a === null || a === undefined) return b === null || b === undefined ? 0 : 1;
    if (b === null || b === undefined) return -1;
    if (typeof a === "number" && typeof b === "number") return a - b;
    return String(a).localeCompare(String(b), undefined, { numeric: true });
  }

  // A table of `columns` ({key, label, group, cell?}) over rows (arrays, one value a column),
  // sorted by clicking a header, filtered by a text box and a predicate, shown a page at once.
  class Table {
    constructor(container, { pageSize = 100, sort = null, filter = null } = {}) {
      this.container = container;
      this.pageSize = pageSize;
      this.sort = sort; // {key, direction: 1 | -1}
      this.filter = filter; // row predicate or null
      this.text = "";
      this.page = 0;
      this.columns = [];
      this.rows = [];
    }

    update(columns, rows) {
      this.columns = columns;
      this.rows = rows;
      this.render();
    }

    setText(text) {
      this.text = text.trim().toLowerCase();
      this.page = 0;
      this.render();
    }

    setFilter(filter) {
      this.filter = filter;
      this.page = 0;
      this.render();
    }

    visible() {
      let rows = this.filter ? this.rows.filter(this.filter) : this.rows.slice();
      if (this.text) {
        rows = rows.filter((row) =>
          row.some((value) => format(value).toLowerCase().includes(this.text)));
      }
      if (this.sort) {
        const at = this.columns.findIndex((c) => c.key === this.sort.key);
        if (at >= 0) {
          const direction = this.sort.direction;
          rows.sort((a, b) => {
            const nullFirst = a[at] === null || a[at] === undefined;
            const nullSecond = b[at] === null || b[at] === undefined;
            if (nullFirst || nullSecond) return compare(a[at], b[at]);
            return direction * compare(a[at], b[at]);
          });
        }
      }
      return rows;
    }

    header() {
      const head = element("thead");
      const groups = [];
      for (const column of this.columns) {
        const last = groups[groups.length - 1];
        if (last && last.group === column.group) last.span += 1;
        else groups.push({ group: column.group, span: 1 });
      }
      if (groups.some((g) => g.group)) {
        head.append(element("tr", { class: "group" }, groups.map((g) =>
          element("th", { colspan: g.span, text: g.group || "" }))));
      }
      head.append(element("tr", {}, this.columns.map((column) => {
        const th = element("th", { class: "sortable", "data-key": column.key,
                                   text: column.label });
        if (this.sort && this.sort.key === column.key) {
          th.setAttribute("aria-sort", this.sort.direction > 0 ? "ascending" : "descending");
        }
        th.addEventListener("click", () => {
          const same = this.sort && this.sort.key === column.key;
          this.sort = { key: column.key, direction: same ? -this.sort.direction : -1 };
          this.render();
        });
        return th;
      })));
      return head;
    }

    render() {
      const rows = this.visible();
      const pages = Math.max(1, Math.ceil(rows.length / this.pageSize));
      this.page = Math.min(this.page, pages - 1);
      const shown = rows.slice(this.page * this.pageSize, (this.page + 1) * this.pageSize);
      const body = element("tbody", {}, shown.map((row) => element("tr", {},
        this.columns.map((column, at) => {
          const value = row[at];
          const cell = element("td", typeof value === "number" ? { class: "num" } : {});
          cell.append(column.cell ? column.cell(value, row) : format(value));
          return cell;
        }))));
      const table = element("table", {}, [this.header(), body]);
      const pager = element("div", { class: "controls muted" });
      pager.append(`${rows.length} of ${this.rows.length} rows`);
      if (pages > 1) {
        const button = (label, page) => {
          const b = element("button", { type: "button", text: label });
          b.disabled = page < 0 || page >= pages;
          b.addEventListener("click", () => { this.page = page; this.render(); });
          return b;
        };
        pager.append(button("previous", this.page - 1), `page ${this.page + 1} of ${pages}`,
                     button("next", this.page + 1));
      }
      this.container.replaceChildren(element("div", { class: "scroll" }, [table]), pager);
    }
  }

  // How a physics engine (a run's, or the other one its check lifted in) is named on a page.
  const ENGINE_NAMES = { pybullet: "PyBullet", mujoco: "MuJoCo" };
  const engineName = (key) => ENGINE_NAMES[key] || key;

  return { Unauthorized, api, engineName, imageUrl, download, charts, poll, format, element,
           state, when, valueRange, Table };
})();
