from .cli import main

if __name__ == "__main__":  # not when multiprocessing spawns a Dask worker from it
    main()
