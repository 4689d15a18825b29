fruit_count: [20, 20]
