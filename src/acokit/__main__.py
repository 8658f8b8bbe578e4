from acokit.cli import main

main()
