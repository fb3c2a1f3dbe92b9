/* crash: opens its window, makes a few GL calls, then dies of SIGSEGV in main before any frame. litmus trace must
 * say it crashed, in one line (exit 2), and leave no process behind. */
#include <GL/freeglut.h>
#include <signal.h>

int main(int argc, char **argv)
{
    glutInit(&argc, argv);
    glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB);
    glutInitWindowSize(64, 64);
    glutCreateWindow("crash");
    glEnable(GL_LIGHTING);
    glClear(GL_COLOR_BUFFER_BIT);
    raise(SIGSEGV);
    return 0;
}
