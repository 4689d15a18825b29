trial: {budget: .nan}
