/** `plotly.js/lib/core` (plotly's core, scatter traces only) has the API of the full package. */
declare module 'plotly.js/lib/core' {
  import * as Plotly from 'plotly.js';
  export default Plotly;
}
