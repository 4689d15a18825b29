trial: {budget: 30}
---
trial: {budget: 40}
