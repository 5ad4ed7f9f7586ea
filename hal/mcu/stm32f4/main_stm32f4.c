/*
 * main_stm32f4.c - the SINS board image: bring up the HAL, initialise the
 * application (app_init puts the newest valid calibration of the two-slot
 * store in force, firmware/src/store.c; none: nominal, flag 15), run the
 * application loop.
 */
#include "sins/app.h"
#include "sins_hal.h"
#include "stm32f4_irq.h"

static sins_app_t app;

int main(void)
{
    if (hal_init() < 0 || app_init(&app, NULL) < 0) {
        stm32_fatal();
    }
    hal_gpio_write(SINS_GPIO_STATUS, true);
    (void)app_run(&app);
    stm32_fatal(); /* sensors stopped: FAULT, watchdog reset */
}
