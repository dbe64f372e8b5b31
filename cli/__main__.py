from auvmodel.cli.main import main

main()
