fruit_count: [6.5, 7]
