// cutsim's viewer, part 4 of 4: the report's tables. A click on a header sorts by that column, and
// the results table's column chooser hides or shows columns.

  // Column choosers: a box per column of the results table shows or hides its cells.
  for (const chooser of document.querySelectorAll("details.columns")) {
    const table = chooser.nextElementSibling?.querySelector("table");
    if (!table) continue;
    for (const box of chooser.querySelectorAll("input[data-column]")) {
      box.addEventListener("change", () => {
        const column = Number(box.dataset.column);
        for (const row of table.rows) if (row.cells[column]) row.cells[column].hidden = !box.checked;
      });
    }
  }

  // Sortable tables: a click on a header sorts by that column (numbers by value), again to reverse.
  for (const table of document.querySelectorAll("table.sortable")) {
    table.querySelectorAll("th").forEach((th, column) => {
      th.addEventListener("click", () => {
        const body = table.tBodies[0], rows = Array.from(body.rows);
        const ascending = th.dataset.order !== "asc";
        table.querySelectorAll("th").forEach((h) => delete h.dataset.order);
        th.dataset.order = ascending ? "asc" : "desc";
        const key = (row) => {
          const cell = row.cells[column], v = cell.dataset.value;
          return v !== undefined ? parseFloat(v) : cell.textContent;
        };
        rows.sort((a, b) => {
          const x = key(a), y = key(b);
          const order = typeof x === "number" && typeof y === "number" ? (isNaN(x) - isNaN(y)) || x - y : String(x).localeCompare(String(y));
          return ascending ? order : -order;
        });
        rows.forEach((r) => body.appendChild(r));
      });
    });
  }
