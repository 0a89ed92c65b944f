name: t
duration_s: 10
grid: {cells: [4, 4, 1], spacing_m: [1, 1, 1], origin_m: [0, 0, 2]}
vehicles:
  - {id: 1, start_m: [1, 1, 2.5], heading_deg: 0}
