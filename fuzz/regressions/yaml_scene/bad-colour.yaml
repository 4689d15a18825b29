boxes:
  - {size: [1, 1, 1], color: [2, 0, 0]}
