# prototype_tries far beyond its range [0, 10000]
prototype_tries: 1000000000
