%%Y••••M•••ML:YAL:1.1
-/-%YA