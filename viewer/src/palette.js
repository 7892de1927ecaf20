// Colours by kind of item, shared by the 3D view, the planes, the legend and the list, so one
// curve looks the same everywhere. Surfaces bring their own colour (A blue, B orange, scenes grey).
export const KIND_COLOURS = {
  transversal: '#d62728',
  tangential: '#9467bd',
  closed: '#2ca02c',
  point: '#111111',
  overlap: '#e377c2',
  unresolved: '#8c8c8c',
};
export const HIGHLIGHT = '#00b7ff';

export const KIND_LABELS = {
  transversal: 'transversal',
  tangential: 'tangential',
  closed: 'closed',
  point: 'isolated point',
  overlap: 'overlap region',
  unresolved: 'unresolved box',
};
