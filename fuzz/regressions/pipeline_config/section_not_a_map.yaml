fuser: 3
