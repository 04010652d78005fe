// A step's raw samples (NPY float64, shape (N, 7): t in s, acc_x…z, gyro_x…z — docs/formats.md)
// and their overlapping Allan deviation at octave-spaced averaging times.

const COLUMNS = ['acc_x', 'acc_y', 'acc_z', 'gyro_x', 'gyro_y', 'gyro_z'];
const COLOURS = ['#d62728', '#2ca02c', '#1f77b4', '#ff7f0e', '#17becf', '#9467bd'];

export function parseNpy(buffer) {
  const bytes = new Uint8Array(buffer);
  const magic = String.fromCharCode(...bytes.slice(0, 6));
  if (magic !== '\x93NUMPY') throw new Error('not an NPY file');
  const major = bytes[6];
  const view = new DataView(buffer);
  const headerLen = major === 1 ? view.getUint16(8, true) : view.getUint32(8, true);
  const start = major === 1 ? 10 : 12;
  const header = new TextDecoder().decode(bytes.slice(start, start + headerLen));
  if (!/'descr':\s*'[<=]f8'/.test(header)) throw new Error('not float64 little-endian');
  if (/'fortran_order':\s*True/.test(header)) throw new Error('Fortran order');
  const shape = /'shape':\s*\((\d+),\s*(\d*)\)/.exec(header);
  if (!shape) throw new Error('no shape');
  const rows = Number(shape[1]);
  const cols = shape[2] ? Number(shape[2]) : 1;
  const offset = start + headerLen;
  const data = new Float64Array(buffer.slice(offset, offset + rows * cols * 8));
  return { rows, cols, at: (r, c) => data[r * cols + c] };
}

// Overlapping ADEV of x (sampled every tau0 s) at m = 1, 2, 4, … ≤ N/4, via cumulative sums.
export function allanDeviation(x, tau0) {
  const n = x.length;
  const sum = new Float64Array(n + 1);
  for (let i = 0; i < n; ++i) sum[i + 1] = sum[i] + x[i];
  const out = [];
  for (let m = 1; m <= Math.floor(n / 4); m *= 2) {
    let acc = 0;
    let count = 0;
    for (let k = 0; k + 2 * m <= n; ++k) {
      const a = (sum[k + m] - sum[k]) / m;
      const b = (sum[k + 2 * m] - sum[k + m]) / m;
      acc += (b - a) * (b - a);
      ++count;
    }
    if (count) out.push({ x: m * tau0, y: Math.sqrt(acc / (2 * count)) });
  }
  return out;
}

let chart = null;

export function adevPlot(canvas, array) {
  if (typeof Chart !== 'function') throw new Error('Chart.js is not installed');
  if (array.cols < 7 || array.rows < 8) throw new Error('too few samples or columns');
  const tau0 = (array.at(array.rows - 1, 0) - array.at(0, 0)) / (array.rows - 1);
  const datasets = COLUMNS.map((name, i) => {
    const x = new Float64Array(array.rows);
    for (let r = 0; r < array.rows; ++r) x[r] = array.at(r, i + 1);
    return { label: name, data: allanDeviation(x, tau0), borderColor: COLOURS[i], backgroundColor: COLOURS[i],
      borderWidth: 1.5, pointRadius: 2, borderDash: i >= 3 ? [6, 4] : [] };
  });
  if (chart) chart.destroy();
  chart = new Chart(canvas, {
    type: 'line',
    data: { datasets },
    options: {
      animation: false, responsive: true, maintainAspectRatio: false, parsing: false,
      scales: {
        x: { type: 'logarithmic', title: { display: true, text: 'τ (s)' } },
        y: { type: 'logarithmic', title: { display: true, text: 'ADEV (m/s², rad/s)' } },
      },
      plugins: { legend: { position: 'bottom', labels: { boxWidth: 12 } } },
    },
  });
}
