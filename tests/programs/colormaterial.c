/* colormaterial: glColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE) with glColor changing between three spheres
 * (the Red Book's colormat.c). The glMaterialfv calls before glEnable(GL_COLOR_MATERIAL) set a specular
 * highlight, which colour material leaves alone, and a diffuse colour, which enabling it replaces at once with
 * the current colour. The middle sphere is green in frame 0 and blue in frame 1. */
#include <GL/freeglut.h>
#include <math.h>

#define PI 3.14159265f

static int frames = 0;

/* A sphere of radius r as triangle strips between latitude rings, the normal of each vertex its direction. */
static void sphere(float r, int slices, int stacks)
{
    for (int i = 0; i < stacks; ++i) {
        float a0 = PI * ((float)i / stacks - 0.5f), a1 = PI * ((float)(i + 1) / stacks - 0.5f);
        glBegin(GL_TRIANGLE_STRIP);
        for (int j = 0; j <= slices; ++j) {
            float b = 2.0f * PI * (float)j / slices;
            float x1 = cosf(a1) * cosf(b), y1 = sinf(a1), z1 = cosf(a1) * sinf(b);
            float x0 = cosf(a0) * cosf(b), y0 = sinf(a0), z0 = cosf(a0) * sinf(b);
            glNormal3f(x1, y1, z1);
            glVertex3f(r * x1, r * y1, r * z1);
            glNormal3f(x0, y0, z0);
            glVertex3f(r * x0, r * y0, r * z0);
        }
        glEnd();
    }
}

static void display(void)
{
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glPushMatrix();
    glTranslatef(-1.3f, 0.0f, 0.0f);
    glColor3f(0.9f, 0.2f, 0.2f);
    sphere(0.6f, 20, 12);
    glTranslatef(1.3f, 0.0f, 0.0f);
    if (frames == 0)
        glColor3f(0.2f, 0.8f, 0.3f);
    else
        glColor3f(0.2f, 0.3f, 0.9f);
    sphere(0.6f, 20, 12);
    glTranslatef(1.3f, 0.0f, 0.0f);
    glColor4f(0.9f, 0.8f, 0.1f, 1.0f);
    sphere(0.6f, 20, 12);
    glPopMatrix();
    glutSwapBuffers();
    if (++frames == 2)
        glutLeaveMainLoop();
}

static void reshape(int w, int h)
{
    glViewport(0, 0, w, h);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(-2.0, 2.0, -2.0, 2.0, -10.0, 10.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
}

static void idle(void)
{
    glutPostRedisplay();
}

int main(int argc, char **argv)
{
    const GLfloat diffuse[] = {0.5f, 0.5f, 0.5f, 1.0f}, specular[] = {1.0f, 1.0f, 1.0f, 1.0f};
    const GLfloat light_position[] = {1.0f, 1.0f, 1.0f, 0.0f};
    glutInit(&argc, argv);
    glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH);
    glutInitWindowSize(128, 128);
    glutCreateWindow("colormaterial");
    glShadeModel(GL_SMOOTH);
    glEnable(GL_DEPTH_TEST);
    glMaterialfv(GL_FRONT, GL_DIFFUSE, diffuse);
    glMaterialfv(GL_FRONT, GL_SPECULAR, specular);
    glMaterialf(GL_FRONT, GL_SHININESS, 25.0f);
    glLightfv(GL_LIGHT0, GL_POSITION, light_position);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE);
    glEnable(GL_COLOR_MATERIAL);
    glutDisplayFunc(display);
    glutReshapeFunc(reshape);
    glutIdleFunc(idle);
    glutMainLoop();
    return 0;
}
