"""sins-board-emu: the SINS board image on emulated STM32F405 peripherals."""
